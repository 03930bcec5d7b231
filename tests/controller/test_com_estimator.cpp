// CoM-offset estimation (eqs. 14-16, Lemma 1) against synthetic rigid-body wrenches.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "controller/com_estimator.hpp"

namespace ctl = wabench::controller;
using ctl::Vec3;

namespace {

constexpr double kMass = 1.0;
const Vec3 kUp(0.0, 0.0, 9.81);

// Payload force on the robot during a translation with acceleration a: f = -m (a - g).
std::vector<Vec3> translational_forces(int n, double accel_amplitude, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> forces;
  for (int k = 0; k < n; ++k) {
    const Vec3 a(accel_amplitude * u(rng), accel_amplitude * u(rng),
                 0.5 * accel_amplitude * u(rng));
    forces.push_back(-kMass * (a + kUp));
  }
  return forces;
}

ctl::ComAccumulator accumulate(const std::vector<Vec3>& f, const std::vector<Vec3>& tau) {
  ctl::ComAccumulator acc;
  for (std::size_t k = 0; k < f.size(); ++k) acc.add(f[k], tau[k]);
  return acc;
}

}  // namespace

TEST(ComEstimator, NoiseFreeRankThreeRecoversTheOffset) {
  std::mt19937_64 rng(7);
  const Vec3 r(-0.085, 0.012, -0.031);
  const auto f = translational_forces(300, 3.0, rng);
  std::vector<Vec3> tau;
  for (const auto& fk : f) tau.push_back(r.cross(fk));
  const auto s = ctl::solve_com(accumulate(f, tau), 1e-6, 0.002);
  EXPECT_EQ(s.rank, 3);
  EXPECT_LT((s.r_m - r).norm(), 1e-9);
  EXPECT_TRUE(std::isfinite(s.condition_number));
  EXPECT_EQ(s.unobservable_direction, Vec3::Zero());
  // The residual comes from the normal equations: its precision is about sqrt(eps) |tau|.
  EXPECT_LT(s.residual_rms_Nm, 1e-6);
}

TEST(ComEstimator, ParallelForcesLeaveTheComponentAlongFUnobservable) {
  // Lemma 1: forces that never change direction (here a payload at rest, f along -z, with a
  // varying magnitude) determine r only perpendicular to f.
  const Vec3 r(-0.085, 0.02, -0.03);
  const Vec3 dir = Vec3(0.1, -0.2, -1.0).normalized();
  std::vector<Vec3> f, tau;
  for (int k = 0; k < 200; ++k) {
    f.push_back(dir * (8.0 + 0.01 * k));
    tau.push_back(r.cross(f.back()));
  }
  const auto s = ctl::solve_com(accumulate(f, tau), 1e-6, 0.002);
  EXPECT_EQ(s.rank, 2);
  EXPECT_FALSE(std::isfinite(s.condition_number));
  EXPECT_NEAR(std::abs(s.unobservable_direction.dot(dir)), 1.0, 1e-9);
  // What is reported is the observable part, r minus its component along f.
  const Vec3 r_perp = r - dir * dir.dot(r);
  EXPECT_LT((s.r_m - r_perp).norm(), 1e-9);
}

TEST(ComEstimator, SingleSampleIsRankTwoAndMatchesTheClosedForm) {
  const Vec3 r(-0.085, 0.01, 0.0);
  const Vec3 f(0.0, 0.0, -9.81);
  const Vec3 tau = r.cross(f);
  const auto s = ctl::solve_com(accumulate({f}, {tau}), 1e-6, 0.002);
  EXPECT_EQ(s.rank, 2);
  EXPECT_LT((s.r_m - r).norm(), 1e-12);
  // The paper's closed form r = (-tau_y / F_z, tau_x / F_z, 0).
  const Vec3 closed(-tau.y() / f.z(), tau.x() / f.z(), 0.0);
  EXPECT_LT((ctl::single_sample_com(f, tau) - closed).norm(), 1e-15);
}

TEST(ComEstimator, RankDecisionFollowsTheNoiseNotTheDefaultTolerance) {
  // Nearly vertical forces: numerically rank 3, but r_z would carry centimetres of noise.
  std::mt19937_64 rng(11);
  const Vec3 r(-0.085, 0.0, -0.02);
  const auto f = translational_forces(500, 0.01, rng);
  std::vector<Vec3> tau;
  for (const auto& fk : f) tau.push_back(r.cross(fk));
  const auto acc = accumulate(f, tau);
  const auto noisy_floor = ctl::solve_com(acc, 0.005, 0.002);
  EXPECT_EQ(noisy_floor.rank, 2);
  EXPECT_GT(std::abs(noisy_floor.unobservable_direction.z()), 0.99);
  EXPECT_NEAR(noisy_floor.r_m.x(), r.x(), 1e-6);
  const auto tiny_floor = ctl::solve_com(acc, 1e-9, 0.002);
  EXPECT_EQ(tiny_floor.rank, 3);
}

TEST(ComEstimator, EmptyAccumulatorIsUnobservable) {
  const auto s = ctl::solve_com(ctl::ComAccumulator{}, 0.005, 0.002);
  EXPECT_EQ(s.rank, 0);
  EXPECT_EQ(s.samples, 0);
  EXPECT_EQ(s.r_m, Vec3::Zero());
}

TEST(ComEstimator, TorqueNoiseReachesTheCramerRaoBound) {
  // Forces known exactly, white torque noise sigma, no bias or drift term in the estimator (the
  // plain system): least squares is efficient, so the empirical covariance over many draws
  // equals the Cramer-Rao bound sigma^2 (A^T A)^-1, and so must the covariance the library
  // reports for each draw.
  const int kDraws = 1000;
  const int kSamples = 200;
  const double sigma = 0.01;
  const Vec3 r(-0.085, 0.015, -0.02);
  const std::uint64_t seed = 2024;
  std::mt19937_64 rng(seed);
  const auto f = translational_forces(kSamples, 3.0, rng);
  ctl::ComAccumulator shape;
  for (const auto& fk : f) shape.add(fk, Vec3::Zero());
  const Eigen::Matrix3d crb = sigma * sigma * shape.normal_equations(false).ata.inverse();

  std::normal_distribution<double> noise(0.0, sigma);
  Vec3 sum = Vec3::Zero();
  Vec3 sum2 = Vec3::Zero();
  Eigen::Matrix3d reported = Eigen::Matrix3d::Zero();
  for (int d = 0; d < kDraws; ++d) {
    ctl::ComAccumulator acc;
    for (const auto& fk : f) acc.add(fk, r.cross(fk) + Vec3(noise(rng), noise(rng), noise(rng)));
    const auto s = ctl::solve_com(acc, sigma, 1.0);
    ASSERT_EQ(s.rank, 3) << "seed " << seed << " draw " << d;
    reported = s.covariance_m2;
    const Vec3 e = s.r_m - r;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Vec3 mean = sum / kDraws;
  const Vec3 var = sum2 / kDraws - mean.cwiseProduct(mean);
  EXPECT_LT((reported - crb).norm(), 1e-9 * crb.norm()) << "reported covariance vs the bound";
  for (int i = 0; i < 3; ++i) {
    // 1000 draws: the sample variance is within 20 % of the truth with margin (its relative
    // std is sqrt(2 / 1000) = 4.5 %).
    EXPECT_NEAR(var[i] / reported(i, i), 1.0, 0.2) << "component " << i << " seed " << seed;
    EXPECT_LT(std::abs(mean[i]), 3.0 * std::sqrt(reported(i, i) / kDraws)) << "component " << i;
  }
}

TEST(ComEstimator, ForceNoiseAttenuatesTheEstimateAsPredicted) {
  // With noisy forces (errors in variables) least squares is biased towards zero:
  // E[A^T A] = A0^T A0 + 2 N sigma_f^2 I while E[A^T tau] = A0^T A0 r, so
  // E[r_hat] ~ (A0^T A0 + 2 N sigma_f^2 I)^-1 A0^T A0 r. The test checks that prediction and
  // reports the error against the Cramer-Rao bound of the torque-only case.
  const int kDraws = 400;
  const int kSamples = 200;
  const double sigma_f = 1.0;
  const double sigma_tau = 0.01;
  const Vec3 r(-0.085, 0.015, -0.02);
  const std::uint64_t seed = 99;
  std::mt19937_64 rng(seed);
  const auto f = translational_forces(kSamples, 3.0, rng);
  ctl::ComAccumulator shape;
  for (const auto& fk : f) shape.add(fk, Vec3::Zero());
  const Eigen::Matrix3d ata0 = shape.normal_equations(false).ata;
  const Vec3 predicted =
      (ata0 + 2.0 * kSamples * sigma_f * sigma_f * Eigen::Matrix3d::Identity()).inverse() * ata0 *
      r;
  const Eigen::Matrix3d crb = sigma_tau * sigma_tau * ata0.inverse();

  std::normal_distribution<double> nf(0.0, sigma_f);
  std::normal_distribution<double> nt(0.0, sigma_tau);
  Vec3 sum = Vec3::Zero();
  Vec3 sum2 = Vec3::Zero();
  for (int d = 0; d < kDraws; ++d) {
    ctl::ComAccumulator acc;
    for (const auto& fk : f)
      acc.add(fk + Vec3(nf(rng), nf(rng), nf(rng)), r.cross(fk) + Vec3(nt(rng), nt(rng), nt(rng)));
    const Vec3 e = ctl::solve_com(acc, sigma_tau, 1.0).r_m;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Vec3 mean = sum / kDraws;
  const Vec3 var = sum2 / kDraws - mean.cwiseProduct(mean);
  for (int i = 0; i < 3; ++i) {
    const double se = std::sqrt(var[i] / kDraws);
    const double bias = predicted[i] - r[i];
    EXPECT_NEAR(mean[i], predicted[i], 3.0 * se + 0.1 * std::abs(bias))
        << "component " << i << " seed " << seed;
    const double rms = std::sqrt(var[i] + (mean[i] - r[i]) * (mean[i] - r[i]));
    std::printf(
        "component %d: rms error %.3f mm, bias %.3f mm (predicted %.3f), CRB(torque) %.3f mm\n", i,
        rms * 1e3, (mean[i] - r[i]) * 1e3, bias * 1e3, std::sqrt(crb(i, i)) * 1e3);
    EXPECT_GT(rms, std::sqrt(crb(i, i)));  // force noise only adds error
  }
}

TEST(ComEstimator, RemovesAConstantForceBiasAndItsLeverTorque) {
  // A rigid payload translating: true force f = -m s. The sensor reads f + b; the torque was
  // moved to the TCP with the biased force, so it carries lever x b as well.
  std::mt19937_64 rng(11);
  const Vec3 r(-0.085, 0.003, -0.02);
  const Vec3 lever(0.0, 0.0, -0.2);  // p_tcp - p_sensor, tool pointing down
  const Vec3 bias(0.12, -0.09, 0.05);
  const auto f_true = translational_forces(400, 1.0, rng);
  ctl::ComAccumulator acc;
  for (const auto& f : f_true) {
    const Vec3 f_meas = f + bias;
    const Vec3 tau_tcp = r.cross(f) - lever.cross(bias);
    const Vec3 s = -f / kMass;  // specific force, as the accelerometer gives it
    acc.add(f_meas, tau_tcp, lever, f_meas + kMass * s, s);
  }
  EXPECT_LT((acc.force_bias() - bias).norm(), 1e-12);
  const auto plain = ctl::solve_com(acc.normal_equations(false), 1e-6, 1.0);
  const auto unbiased = ctl::solve_com(acc.normal_equations(true), 1e-6, 1.0);
  // The lever term alone moves the plain estimate by about |lever| |b| / (m g): millimetres.
  EXPECT_GT((plain.r_m - r).head<2>().norm(), 1e-3);
  EXPECT_LT((unbiased.r_m - r).norm(), 1e-9);
  EXPECT_LT(unbiased.residual_rms_Nm, 1e-6);
  // Per sample, unbias() gives the same correction.
  Vec3 f = f_true.front() + bias;
  Vec3 tau = r.cross(f_true.front()) - lever.cross(bias);
  acc.unbias(f, tau, lever);
  EXPECT_LT((f - f_true.front()).norm(), 1e-12);
  EXPECT_LT((tau - r.cross(f_true.front())).norm(), 1e-12);
}

TEST(ComEstimator, ReportedCovarianceCoversAConstantTorqueBias) {
  // White torque noise plus a torque bias constant over the window (the sensor's drift since
  // the tare), drawn afresh per window: the covariance the library reports under that noise
  // model must match the empirical covariance of r over many windows. Forces near gravity with
  // small accelerations, as in a transport: the bias moves the horizontal r by d / (m g).
  const int kDraws = 1000;
  const int kSamples = 300;
  const double sigma = 0.005;
  const double bias_std = 0.004;
  const Vec3 r(-0.085, 0.01, -0.02);
  const std::uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  const auto f = translational_forces(kSamples, 3.0, rng);
  ctl::ComNoiseModel model;
  model.white_std_Nm = sigma;
  model.torque_bias_std_Nm = bias_std;
  std::normal_distribution<double> white(0.0, sigma);
  std::normal_distribution<double> bias(0.0, bias_std);
  Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d reported = Eigen::Matrix3d::Zero();
  for (int d = 0; d < kDraws; ++d) {
    const Vec3 b(bias(rng), bias(rng), bias(rng));
    ctl::ComAccumulator acc;
    for (const auto& fk : f)
      acc.add(fk, r.cross(fk) + b + Vec3(white(rng), white(rng), white(rng)));
    const auto s = ctl::solve_com(acc.normal_equations(false), model, 1.0);
    ASSERT_EQ(s.rank, 3) << "seed " << seed << " draw " << d;
    reported = s.covariance_m2;
    const Vec3 e = s.r_m - r;
    sum2 += e * e.transpose();
  }
  const Eigen::Matrix3d empirical = sum2 / kDraws;
  // The bias term dominates the horizontal axes (about 20x the white share here).
  const Eigen::Matrix3d white_only =
      ctl::solve_com(accumulate(f, std::vector<Vec3>(f.size(), Vec3::Zero())), sigma, 1.0)
          .covariance_m2;
  EXPECT_GT(reported(0, 0), 10.0 * white_only(0, 0));
  for (int i = 0; i < 3; ++i) {
    // 1000 draws: the variance ratio within 15 % (its relative std is 4.5 %).
    EXPECT_NEAR(empirical(i, i) / reported(i, i), 1.0, 0.15) << "component " << i;
  }
}

TEST(ComEstimator, TheResidualOfFilteredSamplesIsScaledToRawNoise) {
  // Filtered samples carry 1 / correlation of the raw variance: with the correlation given,
  // a residual-driven sigma reads as the raw-sample noise again.
  std::mt19937_64 rng(5);
  const auto f = translational_forces(400, 3.0, rng);
  std::normal_distribution<double> noise(0.0, 0.01);
  ctl::ComAccumulator acc;
  for (const auto& fk : f) acc.add(fk, Vec3(-0.05, 0.0, 0.0).cross(fk) + Vec3(noise(rng), 0, 0));
  ctl::ComNoiseModel model;
  model.white_std_Nm = 1e-6;
  const double plain = ctl::solve_com(acc.normal_equations(false), model, 1.0).noise_std_Nm;
  model.filter_correlation = 25.0;
  EXPECT_NEAR(ctl::solve_com(acc.normal_equations(false), model, 1.0).noise_std_Nm, 5.0 * plain,
              1e-12);
}

TEST(ComEstimator, AnUnobservableAxisReportsNoStd) {
  // Forces along z only: r_z is unobservable (Lemma 1). Its axis has no std, the horizontal
  // ones a finite one.
  ctl::ComAccumulator acc;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  const Vec3 r(-0.085, 0.01, -0.02);
  for (int k = 0; k < 300; ++k) {
    const Vec3 fk(0.0, 0.0, -9.81 - 0.5 * std::sin(0.01 * k));
    acc.add(fk, r.cross(fk) + Vec3(noise(rng), noise(rng), noise(rng)));
  }
  const auto s = ctl::solve_com(acc, 0.005, 0.002);
  ASSERT_EQ(s.rank, 2);
  const Vec3 std_m = ctl::axis_std(s.covariance_m2, s);
  EXPECT_TRUE(std::isnan(std_m.z()));
  EXPECT_GT(std_m.x(), 1e-5);
  EXPECT_LT(std_m.x(), 1e-3);
  EXPECT_GT(std_m.y(), 1e-5);
}

namespace {

// One CoM window under a horizontal excitation of amplitude a at w (circle: both axes, a quarter
// period apart; else x only), tapered in and out: the payload force -m s plus a constant force
// bias, the torque about the TCP r x f_true + d + the bias's lever torque, with white noise.
struct ExcitedWindow {
  double mass_kg = 1.0;
  double mass_hat_kg = 1.0;  // the mass the force residual is formed with
  Vec3 r{-0.085, 0.0, -0.002};
  Vec3 torque_bias{0.0, 0.0, 0.0};
  Vec3 force_bias{0.3, -0.2, 0.4};
  Vec3 lever{0.0, 0.0, -0.2};
  bool circle = true;
  double accel = 3.0;
  double freq_Hz = 4.0;
  double window_s = 1.5;
  double torque_noise = 0.0;
  double force_noise = 0.0;
  double force_walk_N_per_sqrt_s = 0.0;  // a random walk on the force bias within the window
};

ctl::ComAccumulator excite(const ExcitedWindow& w, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  ctl::ComAccumulator acc;
  const double dt = 0.002;
  const double om = 2.0 * M_PI * w.freq_Hz;
  Vec3 walk = Vec3::Zero();
  for (double t = dt; t < w.window_s; t += dt) {
    walk += w.force_walk_N_per_sqrt_s * std::sqrt(dt) * Vec3(n(rng), n(rng), n(rng));
    const double taper = std::pow(std::sin(M_PI * t / w.window_s), 2);
    const Vec3 s(w.accel * taper * std::cos(om * t),
                 w.circle ? w.accel * taper * std::sin(om * t) : 0.0, 9.81);
    const Vec3 f_true = -w.mass_kg * s;
    const Vec3 f = f_true + w.force_bias + walk + w.force_noise * Vec3(n(rng), n(rng), n(rng));
    // Measured about the sensor and moved to the TCP with the measured force.
    const Vec3 tau_sensor = (w.r + w.lever).cross(f_true) + w.torque_bias +
                            w.torque_noise * Vec3(n(rng), n(rng), n(rng));
    const Vec3 tau_tcp = tau_sensor - w.lever.cross(f);
    acc.add(f, tau_tcp, w.lever, f + w.mass_hat_kg * s, s);
  }
  return acc;
}

ctl::ComBiasModel bias_model(const ExcitedWindow& w, double bias_std_Nm, double mass_std_kg,
                             const ctl::ComAccumulator& acc) {
  ctl::ComBiasModel m;
  const Vec3 t = w.r.cross(acc.mean_specific_force());
  m.torque_bias_cov_Nm2 = bias_std_Nm * bias_std_Nm * Eigen::Matrix3d::Identity() +
                          mass_std_kg * mass_std_kg * t * t.transpose();
  m.torque_noise_std_Nm = std::max(w.torque_noise, 1e-6);
  m.force_noise_std_N = w.force_noise;
  m.com_from_sensor_m = w.r + w.lever;
  return m;
}

}  // namespace

// Two excited axes measure r from the force's changes: neither a torque bias nor a mass error
// (the window's mean force scaled) reaches it, where the plain fit takes both whole.
TEST(ComJointBias, TwoExcitedAxesMeasureTheOffsetFreeOfTorqueBiasAndMassError) {
  std::mt19937_64 rng(3);
  ExcitedWindow w;
  w.torque_bias = Vec3(0.01, -0.02, 0.005);  // 1-2 mm at 1 kg in the plain fit
  w.mass_hat_kg = 1.02;                      // 2 %: 1.7 mm of r_x in the plain fit
  const ctl::ComAccumulator acc = excite(w, rng);
  const ctl::ComNormalEquations system =
      acc.normal_equations_without(acc.force_bias(w.mass_hat_kg));
  const auto plain = ctl::solve_com(system, 1e-6, 1.0);
  EXPECT_GT((plain.r_m - w.r).head<2>().norm(), 1e-3);
  // A prior far wider than the bias: the changes decide.
  const auto joint = ctl::solve_com_with_torque_bias(system, bias_model(w, 1.0, 1.0, acc), 1.0);
  ASSERT_EQ(joint.rank, 3);
  EXPECT_NEAR(joint.r_m.x(), w.r.x(), 1e-6);
  EXPECT_NEAR(joint.r_m.y(), w.r.y(), 1e-6);
  EXPECT_NEAR(joint.r_m.z(), w.r.z(), 1e-6);
}

// The torque fit's regressor is the measured force: its drift within the window shrinks r (errors
// in variables) by about its variance over the excitation force's, here 0.4 kg at 3 m/s^2 over
// 3 s with the ur5e preset's 0.1 N/sqrt(s) walk. Over 40 windows (measured: r_x = -85 mm comes
// out 3.02 mm short on average, rms 3.80 mm; with the scatter removed -0.065 mm, rms 0.37 mm),
// the plain mean error is above 1.5 mm, the corrected one within 0.2 mm and its rms below half
// the plain one's.
TEST(ComForceError, ADriftingForceShrinksRAndItsScatterRemovesTheShrink) {
  ExcitedWindow w;
  w.mass_kg = w.mass_hat_kg = 0.4;
  w.window_s = 3.0;
  w.force_walk_N_per_sqrt_s = 0.1;
  w.torque_noise = 1e-4;
  double plain_sum = 0.0, fixed_sum = 0.0, plain_sq = 0.0, fixed_sq = 0.0;
  const int windows = 40;
  for (int k = 0; k < windows; ++k) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(100 + k));
    const ctl::ComAccumulator acc = excite(w, rng);
    ctl::ComNormalEquations system = acc.normal_equations_without(acc.force_bias(w.mass_hat_kg));
    // A prior far wider than any bias: r from the changes alone.
    const ctl::ComBiasModel model = bias_model(w, 1.0, 0.0, acc);
    const double plain = ctl::solve_com_with_torque_bias(system, model, 1.0).r_m.x() - w.r.x();
    ctl::remove_force_error(system, acc.residual_scatter(w.mass_hat_kg), acc.mean_lever());
    const double fixed = ctl::solve_com_with_torque_bias(system, model, 1.0).r_m.x() - w.r.x();
    plain_sum += plain;
    fixed_sum += fixed;
    plain_sq += plain * plain;
    fixed_sq += fixed * fixed;
  }
  const double plain_mean = plain_sum / windows, fixed_mean = fixed_sum / windows;
  std::printf("r_x error mean: plain %.3f mm, corrected %.3f mm; rms %.3f / %.3f mm\n",
              plain_mean * 1e3, fixed_mean * 1e3, std::sqrt(plain_sq / windows) * 1e3,
              std::sqrt(fixed_sq / windows) * 1e3);
  EXPECT_GT(plain_mean, 1.5e-3);
  EXPECT_LT(std::abs(fixed_mean), 0.2e-3);
  EXPECT_LT(fixed_sq, 0.25 * plain_sq);
}
