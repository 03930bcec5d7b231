// The tool identification (controller/tool_identification.hpp) against the rigid-body plant: its
// tool's mass and CoM recovered from the motion alone, through a sensor bias and drift that no
// tare removes, with a std that covers the error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/tool_identification.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"

namespace ctl = wabench::controller;
using ctl::Vec3;

namespace {

struct IdRun {
  ctl::ToolEstimate estimate;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  std::vector<ctl::ToolIdStage> stages;
  Vec3 start = Vec3::Zero(), end = Vec3::Zero();
  double top_z_m = -HUGE_VAL;
};

wabench::harness::RigidPlantParams tool_plant(std::uint64_t seed) {
  wabench::harness::RigidPlantParams plant;
  plant.tool_mass_kg = 1.167;
  plant.tool_com_sensor_m = Vec3(0.002, -0.004, 0.06);
  plant.force_noise_std_N = 0.1;
  plant.torque_noise_std_Nm = 0.005;
  plant.accel_noise_std_m_per_s2 = 0.05;
  plant.wrench_drift_per_s << 0.02, -0.01, 0.03, 0.001, 0.0005, -0.0005;
  plant.seed = seed;
  return plant;
}

IdRun identify(const wabench::harness::RigidPlantParams& plant,
               const ctl::ToolIdentificationParams& id = {}) {
  ctl::ControllerParams params;
  params.com.excitation_frequency_Hz = 4.0;
  params.tool.tcp_offset_m = plant.tcp_offset_m;
  // The values to identify are not the identifier's: wrong ones change nothing.
  params.tool.mass_kg = 0.3;
  params.tool.com_sensor_m = Vec3(0.0, 0.0, 0.2);
  ctl::ToolIdentifier identifier(params, id);
  wabench::harness::RigidPlant world(plant);
  IdRun run;
  run.start = world.tcp_position();
  const double dt = params.safety.nominal_period_s;
  ctl::ControllerOutput out;
  for (double t = 0.0; t < 60.0; t += dt) {
    run.status = identifier.step(world.sense(), dt, out);
    if (run.stages.empty() || run.stages.back() != identifier.stage())
      run.stages.push_back(identifier.stage());
    run.top_z_m = std::max(run.top_z_m, world.tcp_position().z());
    if (run.status != ctl::StepStatus::kOk) break;
    world.apply(out, dt);
  }
  run.end = world.tcp_position();
  run.estimate = identifier.estimate();
  return run;
}

}  // namespace

TEST(ToolIdentification, PassesItsStagesAndComesBackWhereItStarted) {
  const IdRun run = identify(tool_plant(1));
  using S = ctl::ToolIdStage;
  const std::vector<S> expected = {S::kSettle, S::kLift,   S::kExcite,
                                   S::kHold,   S::kReturn, S::kDone};
  EXPECT_EQ(run.stages, expected);
  EXPECT_EQ(run.status, ctl::StepStatus::kDone);
  EXPECT_NEAR(run.top_z_m - run.start.z(), 0.05, 0.003);  // the lift, and the circle's plane
  EXPECT_LT((run.end - run.start).norm(), 1e-3);
  EXPECT_TRUE(run.estimate.valid);
  EXPECT_EQ(run.estimate.samples, 4000);  // 8 s at 500 Hz
}

// Over 20 seeds (measured: rms error 1.06 g in the mass, 0.044 / 0.047 / 0.053 mm in the CoM;
// rms z-scores 1.10-1.17): each error within 4 of its reported stds and 4 g / 0.2 mm, the
// z-scores' rms 0.6-1.5.
TEST(ToolIdentification, RecoversThePlantsToolWithAStdThatCoversTheError) {
  const auto truth = tool_plant(1);
  double z2[4] = {0, 0, 0, 0};
  double e2[4] = {0, 0, 0, 0};
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    const ctl::ToolEstimate e = identify(tool_plant(static_cast<std::uint64_t>(seed))).estimate;
    ASSERT_TRUE(e.valid) << "seed " << seed;
    const double dm = e.mass_kg - truth.tool_mass_kg;
    const Vec3 dr = e.com_sensor_m - truth.tool_com_sensor_m;
    EXPECT_LT(std::abs(dm), 0.004) << "seed " << seed;
    EXPECT_LT(dr.cwiseAbs().maxCoeff(), 0.2e-3) << "seed " << seed;
    EXPECT_LT(std::abs(dm), 4.0 * e.mass_std_kg) << "seed " << seed;
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(dr[i]), 4.0 * e.com_std_sensor_m[i]) << seed;
    e2[0] += dm * dm;
    for (int i = 0; i < 3; ++i) e2[i + 1] += dr[i] * dr[i];
    z2[0] += dm * dm / (e.mass_std_kg * e.mass_std_kg);
    for (int i = 0; i < 3; ++i)
      z2[i + 1] += dr[i] * dr[i] / (e.com_std_sensor_m[i] * e.com_std_sensor_m[i]);
  }
  for (int i = 0; i < 4; ++i) {
    const double rms = std::sqrt(z2[i] / seeds);
    std::printf("%s: rms error %.4f %s, rms z-score %.2f\n",
                i == 0   ? "mass"
                : i == 1 ? "x"
                : i == 2 ? "y"
                         : "z",
                std::sqrt(e2[i] / seeds) * 1e3, i == 0 ? "g" : "mm", rms);
    EXPECT_GT(rms, 0.6) << i;
    EXPECT_LT(rms, 1.5) << i;
  }
}

TEST(ToolIdentification, NonFiniteInputStopsTheArm) {
  ctl::ControllerParams params;
  ctl::ToolIdentifier identifier(params, {});
  wabench::harness::RigidPlant world(tool_plant(1));
  ctl::ControllerInput in = world.sense();
  in.ft_raw_wrench[2] = NAN;
  ctl::ControllerOutput out;
  EXPECT_EQ(identifier.step(in, params.safety.nominal_period_s, out), ctl::StepStatus::kFault);
  EXPECT_EQ(out.twist_base.norm(), 0.0);
  EXPECT_TRUE(out.diag.faults & ctl::fault::kNonFiniteInput);
  EXPECT_EQ(out.diag.phase, ctl::Phase::kFault);
}

TEST(ToolIdentification, BadParametersNameTheField) {
  const auto message =
      [](const std::function<void(ctl::ControllerParams&, ctl::ToolIdentificationParams&)>& edit) {
        ctl::ControllerParams params;
        ctl::ToolIdentificationParams id;
        edit(params, id);
        try {
          ctl::ToolIdentifier identifier(params, id);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string("accepted");
      };
  using C = ctl::ControllerParams;
  using T = ctl::ToolIdentificationParams;
  EXPECT_NE(message([](C&, T& t) { t.window_s = 1.0; }).find("tool_identification.window_s"),
            std::string::npos);
  EXPECT_NE(message([](C&, T& t) { t.lift_m = -0.01; }).find("tool_identification.lift_m"),
            std::string::npos);
  EXPECT_NE(message([](C&, T& t) { t.blocks = 2; }).find("tool_identification.blocks"),
            std::string::npos);
  EXPECT_NE(message([](C&, T& t) { t.settle_s = NAN; }).find("tool_identification.settle_s"),
            std::string::npos);
  // Fewer excitation periods than blocks.
  EXPECT_NE(message([](C&, T& t) { t.window_s = 4.0; }).find("per block"), std::string::npos);
  EXPECT_NE(message([](C& c, T&) {
              c.com.excitation_accel_m_per_s2 = 0.0;
            }).find("controller.com.excitation_accel_m_per_s2"),
            std::string::npos);
}
