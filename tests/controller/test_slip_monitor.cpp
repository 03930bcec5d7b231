// The slip monitor's parts against synthetic rigid and slipping payload wrenches.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/slip_monitor.hpp"

namespace ctl = wabench::controller;
using ctl::Vec3;

namespace {

const Vec3 kGravity(0.0, 0.0, -9.81);
constexpr double kDt = 0.002;
constexpr double kMass = 1.0;

// Specific force of a tool lifting along z: 0.4 s at rest, then a 0.3 s half-sine acceleration.
Vec3 lift_specific_force(double t) {
  const double a = t > 0.4 && t < 0.7 ? 2.0 * std::sin(M_PI * (t - 0.4) / 0.3) : 0.0;
  return Vec3(0.0, 0.0, a) - kGravity;
}

// The payload's force during the lift: on the table (weight carried by it) until t_lift, then
// hanging; `slip_N` adds a force of a payload accelerating apart from the tool for 0.1 s.
ctl::LiftRecorder record_lift(double slip_N, const Vec3& drift_N, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.02);
  ctl::LiftRecorder recorder(600);
  for (int k = 0; k < 600; ++k) {
    const double t = k * kDt;
    const Vec3 s = lift_specific_force(t);
    const double carried = std::clamp((t - 0.35) / 0.05, 0.0, 1.0);
    Vec3 f = -kMass * s * carried + drift_N + Vec3(noise(rng), noise(rng), noise(rng));
    if (t > 0.45 && t < 0.55) f.x() += slip_N;
    recorder.add(f, s, kDt);
  }
  return recorder;
}

}  // namespace

TEST(SlipMonitor, LiftOfAStickingPayloadLeavesOnlyTheDrift) {
  std::mt19937_64 rng(3);
  const Vec3 drift(0.3, -0.2, 0.4);
  const auto c = record_lift(0.0, drift, rng).check(kMass, kGravity, 0.9, 0.02, 0.25, 0.025, 1.0);
  ASSERT_GT(c.lift_off_s, 0.35);
  EXPECT_LT(c.lift_off_s, 0.41);
  EXPECT_LT((c.drift_N - drift).norm(), 0.01);
  // Noise 0.02 N per axis through a 25 ms low-pass: well below 0.1 N.
  EXPECT_LT(c.max_deviation_N, 0.1);
}

TEST(SlipMonitor, LiftWithTheGraspGivingWayShowsTheSlipForce) {
  std::mt19937_64 rng(3);
  const auto c =
      record_lift(2.0, Vec3::Zero(), rng).check(kMass, kGravity, 0.9, 0.02, 0.25, 0.025, 1.0);
  // 2 N for 0.1 s through a 25 ms low-pass reaches 98 % of it.
  EXPECT_GT(c.max_deviation_N, 1.8);
  EXPECT_LT(c.max_deviation_N, 2.1);
  EXPECT_GT(c.peak_s, 0.5);
  EXPECT_LT(c.peak_s, 0.56);
}

TEST(SlipMonitor, RecorderKeepsItsCapacity) {
  ctl::LiftRecorder recorder(2);
  EXPECT_TRUE(recorder.add(Vec3::Zero(), Vec3::Zero(), kDt));
  EXPECT_TRUE(recorder.add(Vec3::Zero(), Vec3::Zero(), kDt));
  EXPECT_FALSE(recorder.add(Vec3::Zero(), Vec3::Zero(), kDt));
  // Never lifted: no lift-off, no verdict.
  EXPECT_LT(recorder.check(kMass, kGravity, 0.9, 0.02, 0.25, 0.025, 1.0).lift_off_s, 0.0);
}

TEST(SlipMonitor, TiltRegressionRecoversTheSunkenCom) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> torque_noise(0.0, 0.002);
  const Vec3 r(-0.085, 0.004, -0.006);
  const Vec3 offset(0.01, -0.02, 0.0);  // torque bias per axis
  ctl::TiltRegression fit;
  for (int k = 0; k < 200; ++k) {
    const double t = k * kDt;
    const Vec3 a(1.5 * std::sin(2.0 * M_PI * t / 0.4), 0.8 * std::sin(2.0 * M_PI * t / 0.4), 0.0);
    const Vec3 f = -kMass * (a - kGravity);
    const Vec3 tau = r.cross(f) + offset + Vec3(torque_noise(rng), torque_noise(rng), 0.0);
    fit.add(f, tau, r.x(), r.y());
  }
  const auto res = fit.solve(1.0);
  ASSERT_TRUE(res.valid);
  EXPECT_EQ(res.samples, 200);
  // sigma / sqrt(sum of the centred horizontal forces squared): 2 mN m over 200 samples of an
  // rms horizontal force of about 1.2 N, about 0.12 mm; its residual estimate within 10 %.
  const double expected_std = 0.002 / (res.excitation_N * std::sqrt(200.0));
  EXPECT_NEAR(res.white_std_m, expected_std, 0.1 * expected_std);
  EXPECT_NEAR(res.r_z_m, r.z(), 3.0 * res.white_std_m);
}

TEST(SlipMonitor, TiltRegressionWithoutHorizontalForceIsInvalid) {
  ctl::TiltRegression fit;
  for (int k = 0; k < 50; ++k) fit.add(-kMass * (-kGravity), Vec3::Zero(), -0.085, 0.0);
  EXPECT_FALSE(fit.solve(1.0).valid);
}

TEST(SlipMonitor, TiltFromComAndTheAxisItTurnsAbout) {
  const Vec3 up = Vec3::UnitZ();
  const double theta = 6.0 * M_PI / 180.0;
  // A CoM 85 mm off at grasp height turned by theta about the axis up x r_h sinks by r sin theta.
  const Vec3 r0(-0.085, 0.0, 0.0);
  const Vec3 axis = ctl::sinking_axis(r0, up);
  EXPECT_NEAR((axis - Vec3(0.0, -1.0, 0.0)).norm(), 0.0, 1e-12);
  const Vec3 r = Eigen::AngleAxisd(theta, axis) * r0;
  EXPECT_LT(r.z(), 0.0);
  EXPECT_NEAR(ctl::tilt_from_com(r, 0.0, up), theta, 1e-12);
  // With the CoM grasped 10 mm above the TCP.
  const Vec3 r0_high(-0.085, 0.0, 0.010);
  const Vec3 r_high = Eigen::AngleAxisd(theta, axis) * r0_high;
  EXPECT_NEAR(ctl::tilt_from_com(r_high, 0.010, up), theta, 1e-12);
  // No horizontal offset: no gravity torque, no tilt, no axis.
  EXPECT_EQ(ctl::tilt_from_com(Vec3(0.0, 0.0, -0.02), 0.0, up), 0.0);
  EXPECT_EQ(ctl::sinking_axis(Vec3(0.0, 0.0, -0.02), up).norm(), 0.0);
}

// The deferred fit is the regression with r_x, r_y given after the samples: the same r_z and
// std on the same data.
TEST(SlipMonitor, DeferredTiltFitMatchesTheRegressionGivenRxyFirst) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> torque_noise(0.0, 0.002);
  const Vec3 r(-0.085, 0.004, -0.006);
  ctl::TiltRegression known;
  ctl::DeferredTiltFit deferred;
  for (int k = 0; k < 400; ++k) {
    const double t = k * kDt;
    const Vec3 a(2.0 * std::sin(2.0 * M_PI * 2.0 * t), 0.3 * std::cos(2.0 * M_PI * t), 0.1);
    const Vec3 f = -kMass * (a - kGravity);
    const Vec3 tau =
        r.cross(f) + Vec3(0.01, -0.02, 0.0) + Vec3(torque_noise(rng), torque_noise(rng), 0.0);
    known.add(f, tau, r.x(), r.y());
    deferred.add(f, tau);
  }
  const auto a = known.solve(1.3);
  const auto b = deferred.solve(r.x(), r.y(), 1.3);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_EQ(b.samples, 400);
  EXPECT_NEAR(b.r_z_m, a.r_z_m, 1e-9);
  EXPECT_NEAR(b.white_std_m, a.white_std_m, 1e-3 * a.white_std_m);
  EXPECT_NEAR(b.r_z_m, r.z(), 3.0 * b.white_std_m);
}
