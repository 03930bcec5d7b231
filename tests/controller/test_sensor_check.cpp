// The sensor as the tare windows measure it (controller/sensor_check.hpp): white noise from the
// raw differences, drift from successive tares, the warning's bound and what the uncertainty
// then uses.
#include <gtest/gtest.h>

#include <random>

#include "controller/sensor_check.hpp"
#include "controller/wrench_conditioning.hpp"

namespace ctl = wabench::controller;
using ctl::Vec3;
using ctl::Vec6;

namespace {

constexpr double kPeriod = 0.002;

// Quantiles from tables of the chi-square distribution.
TEST(ChiSquare, UpperQuantilesMatchTables) {
  EXPECT_NEAR(ctl::chi_square_upper_quantile(0.01, 1.0), 6.635, 1e-3);
  EXPECT_NEAR(ctl::chi_square_upper_quantile(0.05, 2.0), 5.991, 1e-3);
  EXPECT_NEAR(ctl::chi_square_upper_quantile(0.01, 3.0), 11.345, 1e-3);
  EXPECT_NEAR(ctl::chi_square_upper_quantile(0.01, 10.0), 23.209, 1e-3);
  EXPECT_NEAR(ctl::chi_square_upper_quantile(0.01, 100.0), 135.807, 1e-2);
  EXPECT_NEAR(ctl::chi_square_survival(3.841, 1.0), 0.05, 1e-4);
}

// A still sensor: bias + white noise (force sigma_f, torque sigma_t), optionally a spike, read
// through a conditioner's tare window of `samples` periods (after the filter settled).
ctl::TareMeasurement measure_tare(double sigma_f, double sigma_t, int samples, unsigned seed,
                                  const Vec6& bias, bool spike) {
  ctl::ConditioningParams cp;
  cp.tare_window_s = samples * kPeriod;
  ctl::ToolParams tool;
  tool.mass_kg = 0.0;
  ctl::WrenchConditioner c(cp, tool, kPeriod);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const ctl::ToolFrames frames;
  const Vec3 accel(0.0, 0.0, 9.81);
  const auto sample = [&] {
    Vec6 w = bias;
    for (int i = 0; i < 3; ++i) w[i] += sigma_f * n(rng);
    for (int i = 3; i < 6; ++i) w[i] += sigma_t * n(rng);
    return w;
  };
  for (int k = 0; k < 200; ++k) c.update(sample(), accel, Vec6::Zero(), frames);
  c.begin_tare();
  for (int k = 0; k < samples; ++k) {
    Vec6 w = sample();
    if (spike && k == samples / 2) w[2] += 40.0 * sigma_f;
    c.update(w, accel, Vec6::Zero(), frames);
    c.add_tare_sample();
  }
  EXPECT_TRUE(c.finish_tare());
  return c.last_tare();
}

// 1000 samples: the estimate's relative std is sqrt(3 / 4 / 999) = 2.7 %; 10 % is 3.6 of them.
TEST(TareMeasurement, WhiteNoiseFromDifferencesIgnoresTheBiasAndALoneSpike) {
  const Vec6 bias = (Vec6() << 3.0, -2.0, 11.0, 0.1, -0.2, 0.05).finished();
  for (const bool spike : {false, true}) {
    const ctl::TareMeasurement m = measure_tare(0.3, 0.02, 1000, 11, bias, spike);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.white_std[i], 0.3, 0.03) << i << " spike " << spike;
    for (int i = 3; i < 6; ++i) EXPECT_NEAR(m.white_std[i], 0.02, 0.002) << i << " spike " << spike;
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(m.mean[i], bias[i], 0.05) << i;
    EXPECT_GE(m.differences, 990);
  }
}

ctl::SensorNoiseParams ur5e_like() {
  ctl::SensorNoiseParams p;
  p.force_noise_std_N = 0.1;
  p.torque_noise_std_Nm = 0.005;
  p.force_drift_N_per_sqrt_s = 0.1;
  p.torque_drift_Nm_per_sqrt_s = 0.002;
  return p;
}

// Two tares 8 s apart of a sensor as configured: 500 runs warn in about 1 % (the bound's
// share); 5 of 500 is that, 15 is 4.5 binomial sigma above it.
TEST(SensorCheck, ASensorAsConfiguredRarelyWarns) {
  const ctl::SensorNoiseParams configured = ur5e_like();
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  int warned = 0;
  for (unsigned run = 0; run < 500; ++run) {
    ctl::SensorCheck check(configured, true, 2);
    Vec6 bias = Vec6::Zero();
    const ctl::TareMeasurement first = measure_tare(0.1, 0.005, 250, 100 + run, bias, false);
    check.add_tare(first, 0.5, 0.5);
    // The bias walks for the 8 s between the two windows (and a third of each window).
    const double t = 8.0 - 0.5 + 0.5 / 3.0 + 0.5 / 3.0;
    for (int i = 0; i < 3; ++i) bias[i] += 0.1 * std::sqrt(t) * n(rng);
    for (int i = 3; i < 6; ++i) bias[i] += 0.002 * std::sqrt(t) * n(rng);
    ctl::TareMeasurement second = measure_tare(0.1, 0.005, 250, 900 + run, bias, false);
    check.add_tare(second, 8.5, 0.5);
    warned += check.exceeded() != 0;
    EXPECT_EQ(check.effective().force_drift_N_per_sqrt_s == configured.force_drift_N_per_sqrt_s,
              (check.exceeded() & 0x1C0u) == 0);
  }
  EXPECT_LE(warned, 15);
  std::printf("warned in %d of 500 runs\n", warned);
}

// A sensor three times noisier and drifting ten times faster than configured: every component
// named, and the uncertainty uses what was measured.
TEST(SensorCheck, ANoisierSensorIsNamedAndItsNoiseUsed) {
  const ctl::SensorNoiseParams configured = ur5e_like();
  ctl::SensorCheck check(configured, true, 2);
  const ctl::TareMeasurement first = measure_tare(0.3, 0.015, 250, 3, Vec6::Zero(), false);
  check.add_tare(first, 0.5, 0.5);
  EXPECT_EQ(check.exceeded() & ctl::sensor_component::kNoise, ctl::sensor_component::kNoise);
  EXPECT_NEAR(check.effective().force_noise_std_N, 0.3, 0.03);
  EXPECT_NEAR(check.effective().torque_noise_std_Nm, 0.015, 0.0015);
  EXPECT_EQ(check.effective().force_drift_N_per_sqrt_s, 0.1);  // one tare: no drift measured

  // The bias moved by 1 N sqrt(8 s) per force axis: 10x the configured rate's 1 sigma.
  Vec6 moved = Vec6::Zero();
  moved.head<3>() = Vec3(1.0, -1.0, 1.0) * std::sqrt(8.0);
  const ctl::TareMeasurement second = measure_tare(0.3, 0.015, 250, 4, moved, false);
  check.add_tare(second, 8.5, 0.5);
  EXPECT_EQ(check.exceeded() & 0x1C0u, 0x1C0u) << ctl::describe_sensor_components(check.exceeded());
  EXPECT_EQ(check.exceeded() & 0xE00u, 0u);  // the torque did not move
  EXPECT_NEAR(check.effective().force_drift_N_per_sqrt_s, 1.0, 0.1);
  EXPECT_EQ(check.effective().torque_drift_Nm_per_sqrt_s, 0.002);
  EXPECT_EQ(ctl::describe_sensor_components(0x041u), "force_x_noise|force_x_drift");

  // use_measured false: the warning still, the configured values for the uncertainty.
  ctl::SensorCheck stated(configured, false, 2);
  stated.add_tare(first, 0.5, 0.5);
  EXPECT_NE(stated.exceeded(), 0u);
  EXPECT_EQ(stated.effective().force_noise_std_N, 0.1);
}

}  // namespace
