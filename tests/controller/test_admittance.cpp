// Admittance (eqs. 1-3) against the closed-form second-order response.
#include <gtest/gtest.h>

#include <cmath>

#include "controller/admittance.hpp"

namespace ctl = wabench::controller;

namespace {

// Closed-form step response of m x'' + b x' + k x = F from rest, for any damping ratio.
double closed_form_step(double m, double b, double k, double force, double t) {
  const double wn = std::sqrt(k / m);
  const double zeta = b / (2.0 * std::sqrt(k * m));
  const double xs = force / k;
  if (zeta > 1.0) {
    const double s = std::sqrt(zeta * zeta - 1.0);
    const double p1 = -wn * (zeta - s);
    const double p2 = -wn * (zeta + s);
    return xs * (1.0 + (p2 * std::exp(p1 * t) - p1 * std::exp(p2 * t)) / (p1 - p2));
  }
  if (zeta < 1.0) {
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    return xs *
           (1.0 - std::exp(-zeta * wn * t) *
                      (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
  }
  return xs * (1.0 - std::exp(-wn * t) * (1.0 + wn * t));
}

ctl::AdmittanceParams unlimited(double zeta) {
  ctl::AdmittanceParams p;  // M = 4 kg, K = 300 N/m
  p.damping_ratio = ctl::Vec3::Constant(zeta);
  p.max_speed_m_per_s = 1e9;
  p.max_accel_m_per_s2 = 1e9;
  return p;
}

}  // namespace

TEST(Admittance, DefaultsAreThePapersLaterSetting) {
  const ctl::AdmittanceParams p;
  EXPECT_EQ(p.mass_kg, ctl::Vec3::Constant(4.0));
  EXPECT_EQ(p.stiffness_N_per_m, ctl::Vec3::Constant(300.0));
  // B = 4 * 2 * sqrt(M K)
  EXPECT_NEAR(p.damping()[0], 8.0 * std::sqrt(1200.0), 1e-12);
}

class AdmittanceStep : public ::testing::TestWithParam<double> {};

TEST_P(AdmittanceStep, MatchesClosedFormAtSampleInstants) {
  const double zeta = GetParam();
  const auto params = unlimited(zeta);
  ctl::AdmittanceModel model(params, 0.002);
  model.reset(ctl::Vec3::Zero());
  const ctl::Vec3 force(6.0, -3.0, 1.5);
  const double dt = 0.002;
  double worst = 0.0;
  for (int k = 1; k <= 5000; ++k) {
    model.step(force, ctl::Vec3::Zero());
    for (int i = 0; i < 3; ++i) {
      const double expected = closed_form_step(params.mass_kg[i], params.damping()[i],
                                               params.stiffness_N_per_m[i], force[i], k * dt);
      worst = std::max(worst, std::abs(model.position()[i] - expected));
    }
  }
  // Exact zero-order-hold discretization: only rounding separates it from the closed form.
  EXPECT_LT(worst, 1e-12) << "zeta " << zeta;
}

TEST_P(AdmittanceStep, SteadyStateIsForceOverStiffness) {
  const auto params = unlimited(GetParam());
  ctl::AdmittanceModel model(params, 0.002);
  model.reset(ctl::Vec3(0.1, 0.2, 0.3));
  const ctl::Vec3 ref(0.1, 0.2, 0.3);
  const ctl::Vec3 force(6.0, -3.0, 1.5);
  for (int k = 0; k < 200000; ++k) model.step(force, ref);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(model.position()[i] - ref[i], force[i] / params.stiffness_N_per_m[i], 1e-12);
}

TEST_P(AdmittanceStep, SeveralPeriodsAtOnceEqualThatManySteps) {
  // A missed cycle (dt = k periods) advances k steps of the one discretization, the force held.
  const auto params = unlimited(GetParam());
  ctl::AdmittanceModel one(params, 0.002);
  ctl::AdmittanceModel batched(params, 0.002);
  one.reset(ctl::Vec3::Zero());
  batched.reset(ctl::Vec3::Zero());
  const ctl::Vec3 force(6.0, -3.0, 1.5);
  const ctl::Vec3 ref(0.01, 0.02, -0.03);
  for (int k = 0; k < 300; ++k) {
    const int periods = 1 + k % 3;
    for (int i = 0; i < periods; ++i) one.step(force, ref);
    batched.step(force, ref, periods);
    ASSERT_EQ(one.position(), batched.position()) << "step " << k;
    ASSERT_EQ(one.velocity(), batched.velocity()) << "step " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(DampingRatios, AdmittanceStep, ::testing::Values(0.3, 1.0, 4.0));

TEST(Admittance, ConvergesToANewReference) {
  ctl::AdmittanceModel model(ctl::AdmittanceParams{}, 0.002);
  model.reset(ctl::Vec3::Zero());
  const ctl::Vec3 ref(0.2, -0.1, 0.05);
  for (int k = 0; k < 20000; ++k) model.step(ctl::Vec3::Zero(), ref);
  EXPECT_LT((model.position() - ref).norm(), 1e-9);
}

TEST(Admittance, CompensatedPayloadForceLeavesTheStatePut) {
  // The payload's weight on the robot is -m s; F_exc = m s cancels it (eq. 9), so the input is 0.
  ctl::AdmittanceModel model(ctl::AdmittanceParams{}, 0.002);
  const ctl::Vec3 p0(-0.3, 0.3, 0.02);
  model.reset(p0);
  const double m = 1.2;
  for (int k = 0; k < 5000; ++k) {
    const ctl::Vec3 s(0.3 * std::sin(k * 0.01), 0.0, 9.81 + 0.5 * std::cos(k * 0.02));
    const ctl::Vec3 f_measured = -m * s;
    const ctl::Vec3 f_exc = m * s;
    model.step(f_measured + f_exc, p0);
  }
  EXPECT_LT((model.position() - p0).norm(), 1e-15);
  // Without F_exc the same weight sags the virtual state by m g / K.
  model.reset(p0);
  for (int k = 0; k < 50000; ++k) model.step(ctl::Vec3(0, 0, -m * 9.81), p0);
  EXPECT_NEAR(model.position().z() - p0.z(), -m * 9.81 / 300.0, 1e-9);
}

TEST(Admittance, SpeedAndAccelerationLimitsHold) {
  ctl::AdmittanceParams params;
  params.max_speed_m_per_s = 0.25;
  params.max_accel_m_per_s2 = 1.5;
  ctl::AdmittanceModel model(params, 0.002);
  model.reset(ctl::Vec3::Zero());
  ctl::Vec3 v_prev = ctl::Vec3::Zero();
  bool limited = false;
  for (int k = 0; k < 3000; ++k) {
    limited |= model.step(ctl::Vec3::Zero(), ctl::Vec3(1.0, -1.0, 0.5));
    EXPECT_LE(model.velocity().norm(), 0.25 + 1e-12);
    EXPECT_LE((model.velocity() - v_prev).norm() / 0.002, 1.5 + 1e-9);
    v_prev = model.velocity();
  }
  EXPECT_TRUE(limited);
}

TEST(Admittance, MatrixExponentialOfAKnownMatrix) {
  Eigen::Matrix3d a;
  a << 0, 1, 0, -4, 0, 0, 0, 0, 0;  // harmonic oscillator with w = 2
  const Eigen::Matrix3d e = ctl::expm3(a * 3.0);
  EXPECT_NEAR(e(0, 0), std::cos(6.0), 1e-13);
  EXPECT_NEAR(e(0, 1), std::sin(6.0) / 2.0, 1e-13);
  EXPECT_NEAR(e(1, 0), -2.0 * std::sin(6.0), 1e-13);
  EXPECT_NEAR(e(2, 2), 1.0, 1e-15);
}
