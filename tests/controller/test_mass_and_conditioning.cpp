// Mass estimation (eq. 8) and wrench conditioning (tare, tool removal, matched filtering).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/butterworth.hpp"
#include "controller/mass_estimator.hpp"
#include "controller/wrench_conditioning.hpp"

namespace ctl = wabench::controller;
using ctl::Mat3;
using ctl::Vec3;
using ctl::Vec6;

namespace {

const Vec3 kGravity(0.0, 0.0, -9.81);

// A smooth translational acceleration profile [m/s^2], upward on average like a lift-off.
Vec3 accel_profile(double t) {
  return Vec3(0.5 + 1.5 * std::sin(2.0 * t), 0.3 - 0.8 * std::sin(3.1 * t + 0.4),
              1.5 + 1.1 * std::cos(1.7 * t));
}

struct Scene {
  double payload_kg = 0.9;
  Vec3 r_tcp_base{-0.085, 0.01, -0.015};  // payload CoM from the TCP
  double tool_kg = 1.1;
  Vec3 tool_com_sensor{0.0, 0.005, 0.07};
  Vec6 bias = (Vec6() << 1.5, -0.7, 2.0, 0.05, -0.03, 0.01).finished();
  ctl::ToolParams tool_params() const {
    ctl::ToolParams p;
    p.mass_kg = tool_kg;
    p.com_sensor_m = tool_com_sensor;
    p.tcp_offset_m = Vec3(0.0, 0.0, 0.2);
    return p;
  }
};

// The raw sensor reading (sensor frame) for a TCP pose pointing down, acceleration a.
Vec6 raw_wrench(const Scene& sc, const ctl::ToolFrames& fr, const Vec3& a, bool payload) {
  const Vec3 s = a - kGravity;
  const Mat3& R = fr.R_base_sensor;
  Vec3 f = -sc.tool_kg * s;
  Vec3 tau = (R * sc.tool_com_sensor).cross(f);
  if (payload) {
    const Vec3 fp = -sc.payload_kg * s;
    f += fp;
    tau += (fr.p_tcp_base + sc.r_tcp_base - fr.p_sensor_base).cross(fp);
  }
  Vec6 w;
  w << R.transpose() * f, R.transpose() * tau;
  return w + sc.bias;
}

Vec6 down_pose(const Vec3& p) {
  Vec6 pose;
  pose << p, Vec3(M_PI, 0.0, 0.0);
  return pose;
}

// Runs tare at rest, then the payload under the profile; returns the LS mass estimate.
double estimate_mass(const Scene& sc, const ctl::ToolParams& tool_in_controller,
                     ctl::MassMethod method, Vec3* worst_torque_error = nullptr) {
  ctl::ConditioningParams cp;
  ctl::WrenchConditioner cond(cp, tool_in_controller, 0.002);
  ctl::MassParams mp;
  mp.method = method;
  ctl::MassEstimator est(mp);
  const auto fr = ctl::tool_frames(down_pose(Vec3(0.1, 0.5, 0.2)), tool_in_controller);
  cond.begin_tare();
  for (int k = 0; k < 500; ++k) {
    cond.update(raw_wrench(sc, fr, Vec3::Zero(), false), fr.R_base_sensor.transpose() * (-kGravity),
                Vec6::Zero(), fr);
    if (k >= 250) cond.add_tare_sample();
  }
  EXPECT_TRUE(cond.finish_tare());
  Vec3 worst = Vec3::Zero();
  for (int k = 0; k < 3000; ++k) {
    const Vec3 a = accel_profile(k * 0.002);
    const auto& c = cond.update(raw_wrench(sc, fr, a, true),
                                fr.R_base_sensor.transpose() * (a - kGravity), Vec6::Zero(), fr);
    if (k < 250) continue;  // the filter's response to the payload appearing as a step
    est.add(c.f_base, c.specific_force_base);
    const Vec3 expected_tau = sc.r_tcp_base.cross(c.f_base);
    worst = worst.cwiseMax((c.tau_tcp_base - expected_tau).cwiseAbs());
  }
  if (worst_torque_error) *worst_torque_error = worst;
  return est.estimate().mass_kg;
}

}  // namespace

TEST(MassEstimator, ExactOnSyntheticSamplesBothForms) {
  for (const auto method : {ctl::MassMethod::kZAxis, ctl::MassMethod::kLeastSquares}) {
    ctl::MassParams p;
    p.method = method;
    ctl::MassEstimator est(p);
    for (int k = 0; k < 100; ++k) {
      const Vec3 s = accel_profile(0.01 * k) - kGravity;
      est.add(-1.234 * s, s);
    }
    const auto e = est.estimate();
    EXPECT_TRUE(e.valid);
    EXPECT_EQ(e.samples, 100);
    EXPECT_NEAR(e.mass_kg, 1.234, 1e-12);
    EXPECT_LT(e.spread_kg, 1e-12);
  }
}

TEST(MassEstimator, SkipsFreeFallSamplesAndReportsSpread) {
  ctl::MassParams p;
  ctl::MassEstimator est(p);
  EXPECT_FALSE(est.add(Vec3(0, 0, -0.01), Vec3(0.0, 0.0, 0.1)));  // |s| below threshold
  EXPECT_FALSE(est.estimate().valid);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.1);
  for (int k = 0; k < 2000; ++k) est.add(Vec3(n(rng), n(rng), -9.81 + n(rng)), -kGravity);
  const auto e = est.estimate();
  EXPECT_NEAR(e.mass_kg, 1.0, 0.002);
  EXPECT_NEAR(e.spread_kg, 0.1 / 9.81, 0.001);  // per-sample spread: sigma / |s|
}

TEST(WrenchConditioning, ToolWeightAndInertiaRemovedSoTheMassIsExact) {
  const Scene sc;
  // Filters of equal delay on force and acceleration keep f = -m s exact through the filter.
  EXPECT_NEAR(estimate_mass(sc, sc.tool_params(), ctl::MassMethod::kLeastSquares), sc.payload_kg,
              1e-9);
  EXPECT_NEAR(estimate_mass(sc, sc.tool_params(), ctl::MassMethod::kZAxis), sc.payload_kg, 1e-9);
}

TEST(WrenchConditioning, WithoutToolInertiaRemovalTheMassIsWrong) {
  // The control experiment: tare removes the tool's static weight, but if the tool's inertial
  // force is not removed, the gripper's mass leaks into the payload's estimate under motion.
  const Scene sc;
  ctl::ToolParams no_tool = sc.tool_params();
  no_tool.mass_kg = 0.0;
  const double m = estimate_mass(sc, no_tool, ctl::MassMethod::kLeastSquares);
  EXPECT_GT(std::abs(m - sc.payload_kg), 0.05);
}

TEST(WrenchConditioning, TorqueIsMovedFromTheSensorToTheTcp) {
  const Scene sc;
  Vec3 worst;
  estimate_mass(sc, sc.tool_params(), ctl::MassMethod::kLeastSquares, &worst);
  EXPECT_LT(worst.maxCoeff(), 1e-9);  // tau_tcp = r x f, r measured from the TCP
}

TEST(WrenchConditioning, TareRemovesTheBiasAtRest) {
  const Scene sc;
  const auto tool = sc.tool_params();
  ctl::WrenchConditioner cond(ctl::ConditioningParams{}, tool, 0.002);
  const auto fr = ctl::tool_frames(down_pose(Vec3(0.0, 0.6, 0.1)), tool);
  cond.begin_tare();
  for (int k = 0; k < 300; ++k) {
    cond.update(raw_wrench(sc, fr, Vec3::Zero(), false), fr.R_base_sensor.transpose() * (-kGravity),
                Vec6::Zero(), fr);
    cond.add_tare_sample();
  }
  ASSERT_TRUE(cond.finish_tare());
  const auto& c = cond.update(raw_wrench(sc, fr, Vec3::Zero(), false),
                              fr.R_base_sensor.transpose() * (-kGravity), Vec6::Zero(), fr);
  EXPECT_LT(c.f_base.norm(), 1e-12);
  EXPECT_LT(c.tau_tcp_base.norm(), 1e-12);
  EXPECT_LT((cond.bias_sensor() - sc.bias).norm(), 1e-12);
}

// The tare window's spread is the filtered force noise: white noise sigma per axis through the
// 10 Hz filter at 500 Hz keeps sigma / sqrt(22.5) per axis, sqrt(3) of it over three axes.
TEST(WrenchConditioning, TareWindowMeasuresTheFilteredForceNoise) {
  const Scene sc;
  const auto tool = sc.tool_params();
  ctl::WrenchConditioner cond(ctl::ConditioningParams{}, tool, 0.002);
  const auto fr = ctl::tool_frames(down_pose(Vec3(0.0, 0.6, 0.1)), tool);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double sigma_N = 2.0;
  EXPECT_EQ(cond.tare_force_noise_N(), 0.0);  // no tare finished yet
  for (int k = 0; k < 5000; ++k) {
    Vec6 w = raw_wrench(sc, fr, Vec3::Zero(), false);
    for (int i = 0; i < 3; ++i) w[i] += sigma_N * noise(rng);
    cond.update(w, fr.R_base_sensor.transpose() * (-kGravity), Vec6::Zero(), fr);
    if (k == 250) cond.begin_tare();  // after the filter's start-up
    if (k > 250) cond.add_tare_sample();
  }
  ASSERT_TRUE(cond.finish_tare());
  const double expected_N =
      sigma_N * std::sqrt(3.0 * ctl::butterworth_noise_gain(
                                    ctl::ConditioningParams{}.filter_cutoff_Hz, 0.002));
  // 4750 correlated samples (about 210 independent): within 10 %.
  EXPECT_NEAR(cond.tare_force_noise_N(), expected_N, 0.1 * expected_N);
}

TEST(WrenchConditioning, ToolFramesFollowTheTcpOffset) {
  ctl::ToolParams tool;
  tool.tcp_offset_m = Vec3(0.0, 0.0, 0.2);
  const auto fr = ctl::tool_frames(down_pose(Vec3(0.1, 0.5, 0.3)), tool);
  // Tool pointing down: the flange (and sensor) sits 0.2 m above the TCP.
  EXPECT_LT((fr.p_sensor_base - Vec3(0.1, 0.5, 0.5)).norm(), 1e-12);
  EXPECT_LT((fr.R_base_sensor * Vec3::UnitZ() - Vec3(0, 0, -1)).norm(), 1e-12);
}

TEST(Butterworth, UnitDcGainAndAttenuationAtCutoff) {
  ctl::Butterworth2<1> filter(10.0, 0.002);
  Eigen::Matrix<double, 1, 1> x;
  x << 0.0;
  filter.reset(x);
  x << 1.0;
  for (int k = 0; k < 2000; ++k) filter.update(x);
  EXPECT_NEAR(filter.value()[0], 1.0, 1e-12);
  // A sine at the cut-off comes out at 1/sqrt(2).
  filter.clear();
  double peak = 0.0;
  for (int k = 0; k < 5000; ++k) {
    x << std::sin(2.0 * M_PI * 10.0 * k * 0.002);
    filter.update(x);
    if (k > 3000) peak = std::max(peak, std::abs(filter.value()[0]));
  }
  EXPECT_NEAR(peak, 1.0 / std::sqrt(2.0), 0.01);
}

TEST(Butterworth, NoiseGainIsTheVarianceShareOfFilteredWhiteNoise) {
  // 10 Hz at 500 Hz: 2 x noise bandwidth x period = 2 x 11.1 Hz x 2 ms = 0.0444 for a 2nd-order
  // Butterworth; the filtered variance of a long white sequence measures the same share.
  const double gain = ctl::butterworth_noise_gain(10.0, 0.002);
  EXPECT_NEAR(gain, 0.0444, 0.0015);
  ctl::Butterworth2<1> filter(10.0, 0.002);
  filter.reset(Eigen::Matrix<double, 1, 1>::Zero());
  std::mt19937_64 rng(12);
  std::normal_distribution<double> noise(0.0, 1.0);
  double sum2 = 0.0;
  const int n = 400000;
  for (int k = 0; k < n; ++k) {
    const double y = filter.update(Eigen::Matrix<double, 1, 1>(noise(rng)))[0];
    sum2 += y * y;
  }
  // 400000 samples, about 18000 independent: the variance within 3 % (relative std 1 %).
  EXPECT_NEAR(sum2 / n / gain, 1.0, 0.03);
}
