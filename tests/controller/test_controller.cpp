// The whole controller: task sequence against a rigid-body plant, limits under random inputs,
// faults on bad input, parameter validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

#include "controller/controller.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"

namespace ctl = wabench::controller;
using ctl::Phase;
using ctl::Vec3;

namespace {

struct RunResult {
  std::vector<Phase> phases;
  std::vector<int> layers;
  ctl::ControllerOutput last;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  std::vector<Vec3> release_tcp;
  double duration_s = 0.0;
};

// Runs the whole task; on_step sees every step's output.
RunResult run_task(ctl::ControllerParams params, wabench::harness::RigidPlantParams plant,
                   double max_time_s = 200.0,
                   const std::function<void(const ctl::ControllerOutput&)>& on_step = {}) {
  params.tool.mass_kg = plant.tool_mass_kg;
  params.tool.com_sensor_m = plant.tool_com_sensor_m;
  params.tool.tcp_offset_m = plant.tcp_offset_m;
  plant.start_tcp_base_m = params.task.waypoints.start_m;
  ctl::WrenchAwareController controller(params);
  wabench::harness::RigidPlant world(plant);
  RunResult result;
  const double dt = params.safety.nominal_period_s;
  for (double t = 0.0; t < max_time_s; t += dt) {
    result.status = controller.step(world.sense(), dt, result.last);
    if (on_step) on_step(result.last);
    if (result.phases.empty() || result.phases.back() != result.last.diag.phase) {
      result.phases.push_back(result.last.diag.phase);
      result.layers.push_back(result.last.diag.layer);
      if (result.last.diag.phase == Phase::kRelease)
        result.release_tcp.push_back(world.tcp_position());
    }
    if (result.status != ctl::StepStatus::kOk) break;
    world.apply(result.last, dt);
    result.duration_s = t;
  }
  return result;
}

const std::vector<Phase> kOneLayer = {
    Phase::kStartupTare, Phase::kToStart,       Phase::kApproach,    Phase::kDescend,
    Phase::kTare,        Phase::kGrasp,         Phase::kLiftClear,   Phase::kLoadCheck,
    Phase::kComWindow,   Phase::kToMeasurement, Phase::kCreepWindow, Phase::kPrePlace,
    Phase::kPlace,       Phase::kRelease,       Phase::kRetreatLift, Phase::kDone};

}  // namespace

TEST(ControllerTask, PassesEveryPhaseInOrderAndEstimatesThePayload) {
  wabench::harness::RigidPlantParams plant;  // 1 kg, r = (-85, 0, 0) mm, sensor bias
  plant.payload_com_from_tcp_base_m = Vec3(-0.085, 0.004, -0.01);
  const auto r = run_task(ctl::ControllerParams{}, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  EXPECT_EQ(r.phases, kOneLayer);
  const auto& d = r.last.diag;
  EXPECT_NEAR(d.mass.mass_kg, 1.0, 0.01);
  EXPECT_TRUE(d.com.locked);
  EXPECT_NEAR(d.com.used_m.x(), -0.085, 5e-4);
  EXPECT_NEAR(d.com.used_m.y(), 0.004, 5e-4);
  // Eq. 17: release commanded at place - r_xy; the TCP got there within the fine tolerance.
  EXPECT_NEAR(d.placement.place_cmd_base.x(), -0.300 - d.com.used_m.x(), 1e-12);
  ASSERT_EQ(r.release_tcp.size(), 1u);
  EXPECT_LT((r.release_tcp[0] - d.placement.place_cmd_base).norm(),
            ctl::TaskParams{}.fine_tolerance_m);
  EXPECT_GT(r.duration_s, 10.0);
  EXPECT_LT(r.duration_s, 40.0);
}

TEST(ControllerTask, StacksLayersAtIncreasingHeights) {
  ctl::ControllerParams params;
  params.placement.layers = 3;
  params.placement.layer_height_m = 0.041;
  const auto r = run_task(params, wabench::harness::RigidPlantParams{});
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  ASSERT_EQ(r.release_tcp.size(), 3u);
  for (int n = 0; n < 3; ++n)
    EXPECT_NEAR(r.release_tcp[static_cast<std::size_t>(n)].z(), 0.020 + 0.041 * n, 0.003);
  EXPECT_EQ(r.layers.back(), 2);
}

TEST(ControllerTask, NominalPlacementIgnoresTheEstimate) {
  ctl::ControllerParams params;
  params.placement.correction = false;
  const auto r = run_task(params, wabench::harness::RigidPlantParams{});
  ASSERT_EQ(r.status, ctl::StepStatus::kDone);
  EXPECT_NEAR(r.release_tcp.at(0).x(), -0.300, 0.003);
  EXPECT_NEAR(r.last.diag.com.used_m.x(), -0.085, 1e-3);  // estimated all the same
}

// A support higher than planned stops the payload short of its place point: the controller
// releases it there (and says so). Without the option the admittance presses on the stiff
// support until its net motion settles.
bool released_on_contact(const RunResult& r) {
  return (r.last.diag.warnings & ctl::warning::kReleasedOnContact) != 0;
}

TEST(ControllerTask, ReleasesWhereASupportStopsThePayloadInThePlaceSegment) {
  wabench::harness::RigidPlantParams plant;
  plant.support.tcp_z_m = 0.026;  // 6 mm above the place point, below the pre-place point
  const auto r = run_task(ctl::ControllerParams{}, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  EXPECT_EQ(r.phases, kOneLayer);
  EXPECT_TRUE(released_on_contact(r));
  ASSERT_EQ(r.release_tcp.size(), 1u);
  EXPECT_NEAR(r.release_tcp[0].z(), 0.026, 0.001);
  EXPECT_LT((r.release_tcp[0] - r.last.diag.placement.place_cmd_base).head<2>().norm(),
            ctl::TaskParams{}.via_tolerance_m);
}

TEST(ControllerTask, ReleasesWhereASupportStopsThePayloadOnTheWayToPrePlace) {
  wabench::harness::RigidPlantParams plant;
  plant.support.tcp_z_m = 0.040;  // above the pre-place point: the place segment never starts
  const auto r = run_task(ctl::ControllerParams{}, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  const auto pre_place = std::find(r.phases.begin(), r.phases.end(), Phase::kPrePlace);
  ASSERT_NE(pre_place, r.phases.end());
  ASSERT_NE(pre_place + 1, r.phases.end());
  EXPECT_EQ(*(pre_place + 1), Phase::kRelease);
  EXPECT_TRUE(released_on_contact(r));
  EXPECT_NEAR(r.release_tcp.at(0).z(), 0.040, 0.001);
}

// Without compensation the payload sags by m g / K (33 mm at 300 N/m) and meets a support below
// the creep check's hold point (80 mm) before the check: released there, not held against it.
TEST(ControllerTask, ReleasesWhereASupportStopsThePayloadOnTheWayToTheCreepCheck) {
  wabench::harness::RigidPlantParams plant;
  plant.support.tcp_z_m = 0.060;
  ctl::ControllerParams params;
  params.mass.compensation = false;
  const auto r = run_task(params, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  const auto check = std::find(r.phases.begin(), r.phases.end(), Phase::kCreepWindow);
  ASSERT_NE(check, r.phases.end());
  ASSERT_NE(check + 1, r.phases.end());
  EXPECT_EQ(*(check + 1), Phase::kRelease);
  EXPECT_TRUE(released_on_contact(r));
  EXPECT_NEAR(r.release_tcp.at(0).z(), 0.060, 0.001);
  EXPECT_TRUE(std::isnan(r.last.diag.creep.r_z_change_m));  // not judged
}

TEST(ControllerTask, WithoutReleaseOnContactThePlaceSegmentEndsOnlyBySettling) {
  wabench::harness::RigidPlantParams plant;
  plant.support.tcp_z_m = 0.026;
  const auto on_contact = run_task(ctl::ControllerParams{}, plant);
  ctl::ControllerParams params;
  params.task.release_on_contact = false;
  const auto r = run_task(params, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  EXPECT_FALSE(released_on_contact(r));
  EXPECT_TRUE(r.last.diag.warnings & ctl::warning::kSettledOutsideTolerance);
  ASSERT_EQ(r.release_tcp.size(), 1u);
  EXPECT_LT(r.release_tcp[0].z(), 0.026);                // pressed into the support
  EXPECT_GT(r.duration_s, on_contact.duration_s + 0.5);  // after pressing on for a while
}

TEST(ControllerTask, NoSupportNoContactRelease) {
  const auto r = run_task(ctl::ControllerParams{}, wabench::harness::RigidPlantParams{});
  ASSERT_EQ(r.status, ctl::StepStatus::kDone);
  EXPECT_FALSE(released_on_contact(r));
}

// At the sensor's datasheet precision (3.5 N) with a drifting bias the fine tolerance is out of
// reach and the virtual speed never stays below the settle speed, but the net motion over a
// window does: segments end (settled) instead of timing out.
TEST(ControllerTask, CompletesUnderWorstCaseForceNoiseAndDrift) {
  wabench::harness::RigidPlantParams plant;
  plant.force_noise_std_N = 3.5;
  plant.wrench_drift_per_s << 0.0, 0.0, 0.1, 0.0, 0.0, 0.0;
  ctl::ControllerParams params;
  params.sensor.force_noise_std_N = 3.5;  // what the controller is told of its sensor
  const auto r = run_task(params, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  EXPECT_EQ(r.release_tcp.size(), 1u);
}

TEST(ControllerTask, GraspWithoutObjectFaults) {
  wabench::harness::RigidPlantParams plant;
  plant.object_width_m = -1.0;  // fingers close fully, never report an object
  const auto r = run_task(ctl::ControllerParams{}, plant);
  EXPECT_EQ(r.status, ctl::StepStatus::kFault);
  EXPECT_TRUE(r.last.diag.faults & ctl::fault::kGraspFailed);
  EXPECT_EQ(r.last.twist_base, ctl::Vec6::Zero());
}

TEST(ControllerSafety, NonFiniteWrenchNeverReachesTheCommand) {
  ctl::WrenchAwareController controller(ctl::ControllerParams{});
  wabench::harness::RigidPlant world{wabench::harness::RigidPlantParams{}};
  ctl::ControllerOutput out;
  for (int k = 0; k < 1000; ++k) {
    controller.step(world.sense(), 0.002, out);
    world.apply(out, 0.002);
  }
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    ctl::WrenchAwareController c(ctl::ControllerParams{});
    ctl::ControllerInput in = world.sense();
    c.step(in, 0.002, out);
    in.ft_raw_wrench[4] = bad;
    EXPECT_EQ(c.step(in, 0.002, out), ctl::StepStatus::kFault);
    EXPECT_EQ(out.twist_base, ctl::Vec6::Zero());
    EXPECT_TRUE(out.diag.faults & ctl::fault::kNonFiniteInput);
    // Latched: good input afterwards still commands zero until reset().
    EXPECT_EQ(c.step(world.sense(), 0.002, out), ctl::StepStatus::kFault);
    EXPECT_EQ(out.twist_base, ctl::Vec6::Zero());
    c.reset();
    EXPECT_EQ(c.step(world.sense(), 0.002, out), ctl::StepStatus::kOk);
  }
}

TEST(ControllerSafety, BadPeriodFaults) {
  ctl::WrenchAwareController c(ctl::ControllerParams{});
  wabench::harness::RigidPlant world{wabench::harness::RigidPlantParams{}};
  ctl::ControllerOutput out;
  EXPECT_EQ(c.step(world.sense(), 0.0, out), ctl::StepStatus::kFault);
  EXPECT_TRUE(out.diag.faults & ctl::fault::kBadPeriod);
}

TEST(ControllerPeriod, PeriodCountAcceptsWholePeriodsWithinOnePercent) {
  ctl::SafetyParams s;  // 2 ms period, 20 ms largest gap
  struct Case {
    double dt;
    int periods;
  };
  for (const Case c :
       {Case{0.002, 1}, Case{0.002019, 1}, Case{0.001981, 1}, Case{0.004, 2}, Case{0.00401, 2},
        Case{0.02, 10}, Case{0.02001, 10}, Case{0.00203, 0}, Case{0.003, 0}, Case{0.022, 0},
        Case{0.001, 0}, Case{0.0, 0}, Case{-0.002, 0}, Case{std::nan(""), 0}, Case{INFINITY, 0}}) {
    EXPECT_EQ(ctl::period_count(c.dt, s), c.periods) << "dt " << c.dt;
  }
}

// Runs the rigid-plant task, feeding the controller dt from `timestamp(k)`; its outputs by step.
std::vector<ctl::ControllerOutput> run_with_timestamps(const std::function<double(long)>& timestamp,
                                                       long steps) {
  ctl::ControllerParams params;
  wabench::harness::RigidPlantParams plant;
  plant.start_tcp_base_m = params.task.waypoints.start_m;
  params.tool.mass_kg = plant.tool_mass_kg;
  ctl::WrenchAwareController c(params);
  wabench::harness::RigidPlant world(plant);
  std::vector<ctl::ControllerOutput> outs;
  ctl::ControllerOutput out;
  double last = timestamp(0) - 0.002;
  for (long k = 0; k < steps; ++k) {
    ctl::ControllerInput in = world.sense();
    in.timestamp_s = timestamp(k);
    c.step(in, in.timestamp_s - last, out);
    last = in.timestamp_s;
    outs.push_back(out);
    world.apply(out, 0.002);
  }
  return outs;
}

TEST(ControllerPeriod, RobotTimestampsGiveTheSameStepsAsTheNominalPeriod) {
  // Timestamps t0 + k x 0.002 with a large t0 change dt in its last bits on about half of the
  // cycles: one discretization per task means the outputs are bit for bit those of a constant dt.
  const long steps = 6000;
  const auto nominal =
      run_with_timestamps([](long k) { return 0.002 * static_cast<double>(k); }, steps);
  const auto robot =
      run_with_timestamps([](long k) { return 1234.567 + 0.002 * static_cast<double>(k); }, steps);
  long jittered = 0;
  for (long k = 1; k < steps; ++k) {
    const double dt = (1234.567 + 0.002 * static_cast<double>(k)) -
                      (1234.567 + 0.002 * static_cast<double>(k - 1));
    jittered += dt != 0.002 ? 1 : 0;
  }
  EXPECT_GT(jittered, steps / 4) << "the timestamps should jitter dt in its last bits";
  for (long k = 0; k < steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ASSERT_EQ(robot[i].twist_base, nominal[i].twist_base) << "step " << k;
    ASSERT_EQ(robot[i].diag.admittance.p_virtual_base, nominal[i].diag.admittance.p_virtual_base)
        << "step " << k;
    ASSERT_EQ(robot[i].diag.wrench.f_base, nominal[i].diag.wrench.f_base) << "step " << k;
  }
  EXPECT_EQ(robot.back().diag.time_s, nominal.back().diag.time_s);
}

TEST(ControllerPeriod, AMissedCycleAdvancesTwoPeriodsAndIsCounted) {
  ctl::WrenchAwareController c(ctl::ControllerParams{});
  wabench::harness::RigidPlant world{wabench::harness::RigidPlantParams{}};
  ctl::ControllerOutput out;
  ASSERT_EQ(c.step(world.sense(), 0.002, out), ctl::StepStatus::kOk);
  ASSERT_EQ(c.step(world.sense(), 0.00401, out), ctl::StepStatus::kOk);
  EXPECT_EQ(out.diag.periods_this_step, 2);
  EXPECT_EQ(out.diag.missed_periods, 1);
  EXPECT_DOUBLE_EQ(out.diag.time_s, 0.006);
  ASSERT_EQ(c.step(world.sense(), 0.0029, out), ctl::StepStatus::kFault);
  EXPECT_TRUE(out.diag.faults & ctl::fault::kBadPeriod);
}

TEST(ControllerSafety, CommandsRespectLimitsUnderRandomInputs) {
  // Seeded property test; WABENCH_PROPERTY_RUNS scales the count.
  const char* env = std::getenv("WABENCH_PROPERTY_RUNS");
  const int runs = env ? std::atoi(env) : 200;
  const ctl::ControllerParams params;
  for (int run = 0; run < runs; ++run) {
    const std::uint64_t seed = 1000u + static_cast<std::uint64_t>(run);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::bernoulli_distribution rare(0.002);
    ctl::WrenchAwareController c(params);
    ctl::ControllerOutput out;
    ctl::ControllerInput in;
    in.tcp_pose_base << 0.3 * u(rng), 0.5 + 0.2 * u(rng), 0.2 * u(rng), M_PI, 0.0, 0.0;
    for (int k = 0; k < 400; ++k) {
      for (int i = 0; i < 3; ++i) {
        in.tcp_pose_base[i] += 0.001 * u(rng);
        in.tcp_pose_base[i + 3] += 0.01 * u(rng);
        in.tcp_speed_base[i] = 0.5 * u(rng);
        in.ft_raw_wrench[i] = 25.0 * u(rng);
        in.ft_raw_wrench[i + 3] = 3.0 * u(rng);
        in.tool_accelerometer_m_per_s2[i] = 12.0 * u(rng);
      }
      in.gripper.moving = u(rng) > 0.0;
      in.gripper.object_detected = u(rng) > 0.0;
      in.gripper.width_m = 0.07 + 0.07 * u(rng);
      if (rare(rng)) in.ft_raw_wrench[0] = std::nan("");
      // k periods within the 1 % tolerance (k - 1 missed cycles), now and then a bad one.
      const int periods = 1 + static_cast<int>(3.0 * (0.5 + 0.5 * u(rng))) % 3;
      double dt = periods * 0.002 * (1.0 + 0.009 * u(rng));
      if (rare(rng)) dt = 0.002 * (1.5 + u(rng));
      const auto status = c.step(in, dt, out);
      ASSERT_TRUE(out.twist_base.allFinite()) << "seed " << seed << " step " << k;
      ASSERT_LE(out.twist_base.head<3>().norm(), params.admittance.max_speed_m_per_s + 1e-12)
          << "seed " << seed;
      ASSERT_LE(out.twist_base.tail<3>().norm(),
                params.orientation.max_angular_speed_rad_per_s + 1e-12)
          << "seed " << seed;
      ASSERT_TRUE(std::isfinite(out.accel_m_per_s2) && out.accel_m_per_s2 > 0.0);
      if (status == ctl::StepStatus::kFault) {
        ASSERT_EQ(out.twist_base, ctl::Vec6::Zero());
      }
      ASSERT_TRUE(out.diag.admittance.p_virtual_base.allFinite()) << "seed " << seed;
    }
  }
}

TEST(ControllerParams, DefaultsValidate) {
  EXPECT_NO_THROW(ctl::ControllerParams{}.validate());
}

TEST(ControllerParams, BadValuesAreRejectedNamingTheField) {
  struct Case {
    const char* field;
    void (*spoil)(ctl::ControllerParams&);
  };
  const Case cases[] = {
      {"admittance.mass_kg[1]", [](ctl::ControllerParams& p) { p.admittance.mass_kg[1] = -4.0; }},
      {"admittance.stiffness_N_per_m[2]",
       [](ctl::ControllerParams& p) { p.admittance.stiffness_N_per_m[2] = 0.0; }},
      {"admittance.damping_ratio[0]",
       [](ctl::ControllerParams& p) { p.admittance.damping_ratio[0] = std::nan(""); }},
      {"tool.mass_kg", [](ctl::ControllerParams& p) { p.tool.mass_kg = -1.0; }},
      {"conditioning.filter_cutoff_Hz",
       [](ctl::ControllerParams& p) { p.conditioning.filter_cutoff_Hz = 400.0; }},
      {"task.waypoints.place_m[0]",
       [](ctl::ControllerParams& p) { p.task.waypoints.place_m[0] = INFINITY; }},
      {"gripper.grip_force_N", [](ctl::ControllerParams& p) { p.gripper.grip_force_N = 200.0; }},
      {"placement.layers", [](ctl::ControllerParams& p) { p.placement.layers = 0; }},
      {"task.contact_force_N", [](ctl::ControllerParams& p) { p.task.contact_force_N = 0.0; }},
      {"task.contact_time_s", [](ctl::ControllerParams& p) { p.task.contact_time_s = -0.01; }},
      {"safety.max_period_s", [](ctl::ControllerParams& p) { p.safety.max_period_s = 0.001; }},
      {"com.remove_force_error",
       [](ctl::ControllerParams& p) {
         p.com.remove_force_error = true;
         p.com.remove_force_drift = false;
       }},
  };
  for (const auto& c : cases) {
    ctl::ControllerParams p;
    c.spoil(p);
    try {
      ctl::WrenchAwareController controller(p);
      ADD_FAILURE() << c.field << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
}

// A CoM 10 mm below the grasp looks to the wrench like a payload turned by atan(10 / 85) =
// 6.7 deg: judged against com_height_m = 0 it gets the creep verdict and is levelled (the tool
// turned back, eq. 17 from the levelled offset); told its height, it does not; unset, r_z is
// only reported.
TEST(ControllerTask, CreepVerdictLevelsByTheTiltTheGraspedHeightImplies) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_com_from_tcp_base_m = Vec3(-0.085, 0.0, -0.010);
  ctl::ControllerParams params;
  params.com.excitation_accel_m_per_s2 = 0.0;
  params.slip.creep_check = ctl::CreepCheck::kTransport;
  params.slip.com_height_m = 0.0;
  const auto judged = run_task(params, plant);
  ASSERT_EQ(judged.status, ctl::StepStatus::kDone) << ctl::describe_faults(judged.last.diag.faults);
  const auto& d = judged.last.diag;
  EXPECT_TRUE(d.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_NEAR(d.slip.r_z_m, -0.010, 0.002);
  EXPECT_NEAR(d.slip.tilt_deg, std::atan2(0.010, 0.085) * 180.0 / M_PI, 1.5);
  EXPECT_GT(d.slip.detected_s, 0.0);
  // Levelled: the estimated offset (r_xy as locked, r_z of the creep window) turned back to the
  // grasped height, its length kept (85.6 mm).
  const Vec3 r_est(d.com.batch_m.x(), d.com.batch_m.y(), d.slip.r_z_m);
  EXPECT_NEAR(d.com.used_m.norm(), r_est.norm(), 1e-9);
  EXPECT_NEAR(d.com.used_m.z(), 0.0, 1e-9);
  EXPECT_LT(d.com.used_m.x(), d.com.batch_m.x());
  EXPECT_NEAR(d.placement.place_cmd_base.x(), -0.300 - d.com.used_m.x(), 1e-12);

  params.slip.com_height_m = -0.010;
  const auto told = run_task(params, plant);
  ASSERT_EQ(told.status, ctl::StepStatus::kDone);
  EXPECT_FALSE(told.last.diag.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_NEAR(told.last.diag.slip.tilt_deg, 0.0, 1.5);

  params.slip.com_height_m.reset();
  const auto unknown = run_task(params, plant);
  ASSERT_EQ(unknown.status, ctl::StepStatus::kDone);
  EXPECT_FALSE(unknown.last.diag.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_TRUE(std::isnan(unknown.last.diag.slip.tilt_deg));
  EXPECT_NEAR(unknown.last.diag.slip.r_z_m, -0.010, 0.002);
  EXPECT_NEAR(unknown.last.diag.com.used_m.x(), -0.085, 5e-4);

  // The excited check (the default) needs no grasped height: it measures r_z at the lock and
  // judges only its change, so the same payload, not turning, gets no verdict.
  const auto excited = run_task(ctl::ControllerParams{}, plant);
  ASSERT_EQ(excited.status, ctl::StepStatus::kDone);
  EXPECT_FALSE(excited.last.diag.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_NEAR(excited.last.diag.com.batch_m.z(), -0.010, 2e-3);
  EXPECT_NEAR(excited.last.diag.com.used_m.x(), -0.085, 5e-4);
}

// The force drift the CoM fit removes at its lock steps the conditioned force; the gross-slip
// residual moves with it instead of reading the step as slip. The drift here (0.15 N/s in x and
// y; a 0.4 kg payload, so the verdict's limit is its 0.3 N floor) gave payload_slipping at the
// start of to_measurement before.
TEST(ControllerTask, ForceBiasRemovedAtTheComLockIsNotSlip) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_mass_kg = 0.4;
  plant.wrench_drift_per_s << 0.15, 0.15, 0.0, 0.0, 0.0, 0.0;
  double before_lock = NAN, after_lock = 0.0;  // the last in the CoM window, the largest after
  int after_samples = 0;
  const auto r =
      run_task(ctl::ControllerParams{}, plant, 200.0, [&](const ctl::ControllerOutput& out) {
        if (out.diag.phase == Phase::kComWindow) before_lock = out.diag.slip.residual_N;
        if (out.diag.phase == Phase::kToMeasurement) {
          after_lock = std::max(after_lock, out.diag.slip.residual_N);
          ++after_samples;
        }
      });
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  std::printf("slip residual before the lock %.3f N, after it at most %.3f N (%d samples)\n",
              before_lock, after_lock, after_samples);
  ASSERT_GT(after_samples, 5);
  EXPECT_LT(after_lock, before_lock + 0.03);
}

// A payload falling out of the grasp in transport is payload_lost, not gross slip: its force
// vanishes before the slip verdict's debounce ends.
TEST(ControllerTask, DroppedPayloadIsLostNotSlipping) {
  wabench::harness::RigidPlantParams plant;
  plant.grasp.drop_after_s = 4.0;  // in the CoM window or the move to the measurement point
  const auto r = run_task(ctl::ControllerParams{}, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kFault);
  EXPECT_EQ(r.last.diag.faults, ctl::fault::kPayloadLost)
      << ctl::describe_faults(r.last.diag.faults);
  EXPECT_GT(r.last.diag.slip.residual_max_N, 1.0);  // the residual did see it go
}

// ---- the grip force from the measured load (controller.gripper.grip_rule) -------------------

// F = margin (1 + a_max / g) sqrt(W^2 + (tau_h / rho)^2) / (2 mu), by hand for 2 kg at 85 mm:
// W = 19.62 N, tau_h = 1.6677 N m, rho 11.7 mm: sqrt(19.62^2 + 142.54^2) = 143.88 N; times
// 1.05 x 1.2548 / 1.6 = 118.48 N.
TEST(GripRule, ForceHoldsThePeakLoadOnTwoPads) {
  const ctl::GripperParams grip;
  const double w = 2.0 * 9.81;
  EXPECT_NEAR(ctl::grip_force_for_load(w, w * 0.085, grip, 2.5, 9.81), 118.48, 0.01);
  // No offset: the weight alone; twice the friction halves the force.
  ctl::GripperParams grippy = grip;
  grippy.pad_friction = 1.6;
  EXPECT_NEAR(ctl::grip_force_for_load(w, 0.0, grippy, 2.5, 9.81),
              1.05 * (1.0 + 2.5 / 9.81) * w / 3.2, 1e-9);
}

// The staged lift measures the load just clear of the start and raises the force before the
// CoM window: 2 kg at 85 mm asks for 118.5 N, above the 100 N the grasp closed with.
TEST(GripRule, TheStagedLiftRaisesTheForceTheLoadAsksFor) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_mass_kg = 2.0;
  double force_at_com_window = 0.0;
  double force_in_grasp = 0.0;
  const auto r =
      run_task(ctl::ControllerParams{}, plant, 200.0, [&](const ctl::ControllerOutput& out) {
        if (out.diag.phase == Phase::kGrasp) force_in_grasp = out.gripper.force_N;
        if (out.diag.phase == Phase::kComWindow && force_at_com_window == 0.0)
          force_at_com_window = out.gripper.force_N;
      });
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  EXPECT_EQ(r.phases, kOneLayer);
  EXPECT_EQ(force_in_grasp, 100.0);
  const auto& g = r.last.diag.grip;
  EXPECT_NEAR(g.load_weight_N, 2.0 * 9.81, 0.1);
  EXPECT_NEAR(g.load_torque_Nm, 2.0 * 9.81 * 0.085, 0.01);
  EXPECT_NEAR(force_at_com_window, 118.5, 0.5);
  // The CoM lock's m_hat and r_hat ask about the same (never less: the force only rises).
  EXPECT_GE(r.last.gripper.force_N, force_at_com_window);
  EXPECT_NEAR(r.last.gripper.force_N, force_at_com_window, 0.5);
  EXPECT_EQ(r.last.diag.warnings & ctl::warning::kGripInsufficient, 0u);

  // The default 3 m/s^2 excitation grows the apparent gravity by 4.5 %, less than the transport's
  // 2.5 m/s^2 taken as vertical (25.5 %); at 9 m/s^2 it is 35.7 % and asks 118.5 1.357 / 1.255 =
  // 128.2 N, beyond the gripper: set down.
  ctl::ControllerParams shaken;
  shaken.com.excitation_accel_m_per_s2 = 9.0;
  const auto beyond = run_task(shaken, plant);
  ASSERT_EQ(beyond.status, ctl::StepStatus::kDone);
  EXPECT_NE(beyond.last.diag.warnings & ctl::warning::kGripInsufficient, 0u);
  EXPECT_NEAR(beyond.last.diag.grip.required_force_N,
              118.5 * (std::hypot(1.0, 9.0 / 9.81)) / (1.0 + 2.5 / 9.81), 0.5);
}

// A load beyond the gripper (3 kg at 100 mm: 208 N) is set back down where it was picked, and the
// task ends there with grip_insufficient; the paper's fixed force carries it regardless.
TEST(GripRule, ALoadBeyondTheGripperIsSetDownWhereItWasPicked) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_mass_kg = 3.0;
  plant.payload_com_from_tcp_base_m = Vec3(-0.1, 0.0, 0.0);
  const ctl::ControllerParams params;
  const auto r = run_task(params, plant);
  ASSERT_EQ(r.status, ctl::StepStatus::kDone) << ctl::describe_faults(r.last.diag.faults);
  const std::vector<Phase> set_down = {Phase::kStartupTare, Phase::kToStart,     Phase::kApproach,
                                       Phase::kDescend,     Phase::kTare,        Phase::kGrasp,
                                       Phase::kLiftClear,   Phase::kLoadCheck,   Phase::kSetDown,
                                       Phase::kRelease,     Phase::kRetreatLift, Phase::kDone};
  EXPECT_EQ(r.phases, set_down);
  EXPECT_NE(r.last.diag.warnings & ctl::warning::kGripInsufficient, 0u);
  EXPECT_GT(r.last.diag.grip.required_force_N, 200.0);
  EXPECT_EQ(r.last.gripper.force_N, 100.0);  // never commanded beyond what it had
  ASSERT_EQ(r.release_tcp.size(), 1u);
  EXPECT_LT((r.release_tcp[0] - params.task.waypoints.grasp_m).norm(),
            params.task.fine_tolerance_m + 1e-3);

  ctl::ControllerParams fixed;
  fixed.gripper.grip_rule = ctl::GripRule::kFixed;
  const auto paper = run_task(fixed, plant);
  ASSERT_EQ(paper.status, ctl::StepStatus::kDone);
  EXPECT_EQ(std::count(paper.phases.begin(), paper.phases.end(), Phase::kLoadCheck), 0);
  EXPECT_EQ(paper.last.gripper.force_N, 100.0);
  EXPECT_NEAR(paper.release_tcp.at(0).x(), -0.300 + 0.1, 0.003);  // placed as estimated
}

// A closing force above the maximum is refused by name.
TEST(GripRule, TheClosingForceMayNotExceedTheMaximum) {
  ctl::ControllerParams params;
  params.gripper.max_grip_force_N = 80.0;
  try {
    ctl::WrenchAwareController c(params);
    FAIL() << "accepted grip_force_N above max_grip_force_N";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.gripper.grip_force_N"), std::string::npos)
        << e.what();
  }
}

// ---- the CoM window's designed excitation (controller.com.excitation_*) ---------------------

// Gravity and the task's own accelerations leave r along gravity unobservable (rank 2, Lemma 1);
// a horizontal excitation in the CoM window makes it rank 3 and measures r_z. The rigid plant's
// payload hangs 20 mm below the TCP here.
TEST(ComExcitation, AHorizontalExcitationMakesRzObservable) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_com_from_tcp_base_m = Vec3(-0.085, 0.0, -0.02);
  ctl::ControllerParams params;
  params.com.excitation_accel_m_per_s2 = 0.0;
  params.slip.creep_check = ctl::CreepCheck::kTransport;
  const auto without = run_task(params, plant);
  ASSERT_EQ(without.status, ctl::StepStatus::kDone);
  EXPECT_EQ(without.last.diag.com.rank, 2);
  EXPECT_GT(std::abs(without.last.diag.com.unobservable_direction.z()), 0.99);

  params.com.excitation_accel_m_per_s2 = 2.0;  // creep still judged in transport: the same phases
  double peak_accel = 0.0;
  const auto with = run_task(params, plant, 200.0, [&](const ctl::ControllerOutput& out) {
    if (out.diag.phase == Phase::kComWindow)
      peak_accel = std::max(peak_accel, std::abs(out.diag.wrench.specific_force_base.x()));
  });
  ASSERT_EQ(with.status, ctl::StepStatus::kDone);
  EXPECT_EQ(with.last.diag.com.rank, 3);
  EXPECT_NEAR(with.last.diag.com.batch_m.z(), -0.02, 2e-3);
  EXPECT_NEAR(with.last.diag.com.batch_m.x(), -0.085, 5e-4);
  EXPECT_GT(peak_accel, 1.0);  // the excitation reached the tool
  EXPECT_EQ(with.phases, without.phases);
}

// A sensor drifting since the tare (0.1 N/s along the sensor's z, 2 mN m/s about x and y): the
// lift's mass carries the force drift and the plain fit the torque drift and the mass error. The
// circle excites both horizontal axes; the mass from the window's motion and r with the torque
// bias estimated take neither.
TEST(ComExcitation, TheCircleWithTheJointFitTakesNoDriftSinceTheTare) {
  wabench::harness::RigidPlantParams plant;
  plant.payload_com_from_tcp_base_m = Vec3(-0.085, 0.0, -0.02);
  plant.wrench_drift_per_s << 0.0, 0.0, 0.1, 0.002, 0.002, 0.0;
  ctl::ControllerParams params;
  params.com.excitation_frequency_Hz = 4.0;
  // The drift the controller is told of: about what the plant's gives since the tare.
  params.sensor.force_drift_N_per_sqrt_s = 0.2;
  params.sensor.torque_drift_Nm_per_sqrt_s = 0.005;
  const auto plain = run_task(params, plant);
  ASSERT_EQ(plain.status, ctl::StepStatus::kDone);
  const Vec3 plain_error = plain.last.diag.com.batch_m - plant.payload_com_from_tcp_base_m;

  params.com.excitation_pattern = ctl::ExcitationPattern::kCircle;
  params.com.torque_bias = ctl::ComTorqueBias::kEstimated;
  params.mass.motion_refine = true;
  double peak_across = 0.0;
  const auto joint = run_task(params, plant, 200.0, [&](const ctl::ControllerOutput& out) {
    if (out.diag.phase == Phase::kComWindow)
      peak_across = std::max(peak_across, std::abs(out.diag.wrench.specific_force_base.y()));
  });
  ASSERT_EQ(joint.status, ctl::StepStatus::kDone);
  EXPECT_GT(peak_across, 2.0);  // the circle's second axis reached the tool
  EXPECT_EQ(joint.last.diag.com.rank, 3);
  const Vec3 joint_error = joint.last.diag.com.batch_m - plant.payload_com_from_tcp_base_m;
  // Measured: mass error 25.9 g plain, 0.43 g joint; horizontal r error 1.61 mm plain, 0.59 mm
  // joint (the drift's trend within the window is what is left).
  EXPECT_GT(std::abs(plain.last.diag.mass.mass_kg - plant.payload_mass_kg), 0.02);
  EXPECT_GT(plain_error.head<2>().norm(), 1.5e-3);
  EXPECT_LT(std::abs(joint.last.diag.mass.mass_kg - plant.payload_mass_kg), 1e-3);
  EXPECT_LT(joint_error.head<2>().norm(), 0.75e-3);
  EXPECT_LT(std::abs(joint_error.z()), 0.1e-3);
  // The creep check's reference is rescaled to the refined mass: its fit's r scales with
  // 1 / m_hat (2.6 % of the 0.2 m lever here would read as a 5 mm sink).
  EXPECT_EQ(joint.last.diag.warnings & ctl::warning::kPayloadSlipping, 0u)
      << ctl::describe_warnings(joint.last.diag.warnings);
  EXPECT_EQ(joint.phases, plain.phases);
}

// com.target_std_m: the window's length at its lock [s] (its samples).
double locked_window_s(const ctl::ControllerParams& params,
                       const wabench::harness::RigidPlantParams& plant) {
  const auto run = run_task(params, plant);
  EXPECT_EQ(run.status, ctl::StepStatus::kDone);
  return run.last.diag.com.samples * params.safety.nominal_period_s;
}

// The window ends at the target, when the std stops falling, or at the cap.
TEST(ComTargetStd, TheWindowEndsAtTheTargetWhenTheStdStallsOrAtTheCap) {
  wabench::harness::RigidPlantParams plant;
  plant.force_noise_std_N = 0.1;
  plant.torque_noise_std_Nm = 0.005;
  ctl::ControllerParams params;
  params.com.excitation_pattern = ctl::ExcitationPattern::kCircle;
  params.com.torque_bias = ctl::ComTorqueBias::kEstimated;
  params.com.max_window_s = 3.0;
  const double fixed_s = locked_window_s(params, plant);
  EXPECT_NEAR(fixed_s, params.com.window_s, 0.01);
  // Met at the first check (the taper's first half): the window is window_s.
  params.com.target_std_m = 0.01;
  EXPECT_NEAR(locked_window_s(params, plant), params.com.window_s, 0.01);
  // Never met, still falling: held to the cap (whole excitation periods within it).
  params.com.target_std_m = 1e-6;
  const double capped_s = locked_window_s(params, plant);
  EXPECT_GT(capped_s, params.com.max_window_s - 1.0 / params.com.excitation_frequency_Hz - 0.01);
  EXPECT_LE(capped_s, params.com.max_window_s + 0.01);
  // Without an excitation the horizontal std is the torque drift's, which grows with the window:
  // it stops falling at the second check (one check, window_s / 2, of hold).
  params.com.excitation_accel_m_per_s2 = 0.0;
  params.slip.creep_check = ctl::CreepCheck::kTransport;
  EXPECT_NEAR(locked_window_s(params, plant), 1.5 * params.com.window_s, 0.01);
}

TEST(ComTargetStd, TheCapMayNotBeShorterThanTheWindow) {
  ctl::ControllerParams params;
  params.com.target_std_m = 5e-4;
  params.com.max_window_s = 1.0;
  try {
    ctl::WrenchAwareController c(params);
    FAIL() << "accepted max_window_s below window_s";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.com.max_window_s"), std::string::npos)
        << e.what();
  }
}

// ---- creep seen without a prior (controller.slip.creep_check excited) -----------------------

namespace {

struct CreepRun {
  RunResult run;
  double lift_clear_s = -1.0;  // controller time the grasp settled (the plant holds it since)
  double lock_s = -1.0;        // the CoM lock
  double check_s = -1.0;       // the creep window began
};

// The representative payload on the noisy rigid plant (0.1 N, 0.005 N m), the CoM window's
// excitation at 3 m/s^2 and the excited check; the payload turns by turn_deg in the grasp over
// 0.8 s from 3.9 s after the grasp (the transport to the measurement point).
CreepRun run_creep(double turn_deg, ctl::SlipHandling handling, double com_x_m = -0.085) {
  ctl::ControllerParams params;
  params.com.excitation_accel_m_per_s2 = 3.0;
  params.slip.creep_check = ctl::CreepCheck::kExcited;
  params.slip.handling = handling;
  auto plant = wabench::harness::noisy_plant_for(params);
  plant.payload_com_from_tcp_base_m.x() = com_x_m;
  plant.grasp.turn_rate_deg_per_s = turn_deg / 0.8;
  plant.grasp.turn_start_s = 3.9;
  plant.grasp.turn_duration_s = 0.8;
  CreepRun c;
  c.run = run_task(params, plant, 200.0, [&c](const ctl::ControllerOutput& out) {
    const auto& d = out.diag;
    if (c.lift_clear_s < 0.0 && d.phase == Phase::kLiftClear) c.lift_clear_s = d.time_s;
    if (c.lock_s < 0.0 && d.com.locked) c.lock_s = d.time_s;
    if (c.check_s < 0.0 && d.phase == Phase::kCreepWindow) c.check_s = d.time_s;
  });
  return c;
}

}  // namespace

// A 3 deg turn after the lock sinks the 85 mm offset by 85 sin(3 deg) = 4.4 mm: the check window
// above the pre-place point sees r_z's change, the verdict names the turn, and the tool is turned
// back by it before the place. No grasped height is given.
TEST(CreepCheck, ATurnAfterTheLockIsSeenWithoutAGraspedHeight) {
  const CreepRun c = run_creep(3.0, ctl::SlipHandling::kLevel);
  ASSERT_EQ(c.run.status, ctl::StepStatus::kDone) << ctl::describe_faults(c.run.last.diag.faults);
  // The turn lies between the lock and the check: the plant holds the payload from at most
  // gripper.grasp_settle_s (0.5 s) before lift_clear, and at the latest from lift_clear.
  ASSERT_GT(c.lock_s, 0.0);
  EXPECT_LT(c.lock_s, c.lift_clear_s - 0.5 + 3.9);
  EXPECT_GT(c.check_s, c.lift_clear_s + 3.9 + 0.8);
  const auto& d = c.run.last.diag;
  EXPECT_TRUE(d.warnings & ctl::warning::kPayloadSlipping);
  const double sink_m = -0.085 * std::sin(3.0 * M_PI / 180.0);
  EXPECT_NEAR(d.creep.r_z_change_m, sink_m, 3.0 * d.creep.r_z_change_std_m);
  EXPECT_LT(d.creep.r_z_change_std_m, 1e-3);
  EXPECT_NEAR(d.slip.tilt_deg, 3.0, 0.6);
  EXPECT_NE(std::find(c.run.phases.begin(), c.run.phases.end(), Phase::kCreepWindow),
            c.run.phases.end());
  // Levelled: eq. 17 from the offset turned back, its horizontal part longer than the lock's.
  EXPECT_LT(d.com.used_m.x(), d.com.batch_m.x());
}

// The same payload without a turn: r_z's change within its noise, no verdict.
TEST(CreepCheck, AGraspThatHoldsGetsNoVerdict) {
  const CreepRun c = run_creep(0.0, ctl::SlipHandling::kLevel);
  ASSERT_EQ(c.run.status, ctl::StepStatus::kDone) << ctl::describe_faults(c.run.last.diag.faults);
  const auto& d = c.run.last.diag;
  EXPECT_FALSE(d.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_TRUE(std::isfinite(d.creep.r_z_change_m));
  EXPECT_LT(std::abs(d.creep.r_z_change_m), 3.0 * d.creep.r_z_change_std_m);
  EXPECT_NEAR(d.slip.tilt_deg, 0.0, 0.6);
  EXPECT_NEAR(d.com.used_m.x(), d.com.batch_m.x(), 1e-12);
}

// A CoM 1 mm from the grasp axis sinks at most 1 mm whatever the turn, so a change of noise size
// reads as a turn of tens of degrees (gross slip, or a levelling by that much): there the check
// judges nothing. The plant turns it 60 deg after the lock (1 sin 60 deg = 0.87 mm, about 4 sigma
// here, which without that rule is the payload_slipping fault).
TEST(CreepCheck, ACoMNearTheGraspAxisIsNotJudged) {
  const CreepRun c = run_creep(60.0, ctl::SlipHandling::kLevel, -0.001);
  ASSERT_EQ(c.run.status, ctl::StepStatus::kDone) << ctl::describe_faults(c.run.last.diag.faults);
  const auto& d = c.run.last.diag;
  EXPECT_LT(d.creep.r_z_change_m, -2.33 * d.creep.r_z_change_std_m);  // a change past the limit
  EXPECT_FALSE(d.warnings & ctl::warning::kPayloadSlipping);
  EXPECT_NEAR(d.com.used_m.x(), d.com.batch_m.x(), 1e-12);  // not levelled
}

// The check needs the lock's r_z, which only the excitation gives.
TEST(CreepCheck, TheExcitedCheckWithoutAnExcitationIsRejected) {
  ctl::ControllerParams params;
  params.slip.creep_check = ctl::CreepCheck::kExcited;
  params.com.excitation_accel_m_per_s2 = 0.0;
  try {
    ctl::WrenchAwareController c(params);
    FAIL() << "accepted creep_check excited without an excitation";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.com.excitation_accel_m_per_s2"),
              std::string::npos)
        << e.what();
  }
}
