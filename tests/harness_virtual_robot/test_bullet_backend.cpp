// BulletBackend is the simulation `wabench run` runs: the controller driving it cycle by cycle
// through the RobotBackend interface (no sockets) writes the trace run_trial writes, column for
// column, bit for bit; for stacking, the blocks it adds after each release end up where
// run_trial's do.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "e2e_support.hpp"
#include "harness/trial/trial.hpp"
#include "harness/trial/trial_config.hpp"
#include "harness/virtual_robot/bullet_backend.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::harness {
namespace {

namespace ctl = controller;

TrialConfig load(const std::string& name) {
  return trial_config_from_json(
      config::read_json_file(std::string(WABENCH_SOURCE_DIR "/sweeps/") + name));
}

struct BackendRun {
  ctl::StepStatus status = ctl::StepStatus::kOk;
  int releases = 0;
  std::vector<bool> balanced;
};

// The controller against the backend as the virtual UR5e's program drives it (the gripper
// commanded when it changes), writing the trace without ground truth.
BackendRun run_backend(const TrialConfig& config, const std::string& trace_path) {
  BulletBackend backend(config);
  ctl::WrenchAwareController controller(config.controller);
  trace::CsvFile trace_file(trace_path, trace::trace_header());
  ctl::ControllerInput in;
  ctl::ControllerOutput out;
  std::string row;
  bool close = false;
  BackendRun r;
  const long max_steps = std::lround(config.trial.max_time_s / kCyclePeriod_s);
  for (long k = 0; k < max_steps; ++k) {
    const RobotSnapshot s = backend.snapshot();
    in.timestamp_s = backend.sim().truth().timestamp_s;
    in.q_rad = s.actual_q_rad;
    in.qd_rad_per_s = s.actual_qd_rad_per_s;
    in.tcp_pose_base = s.actual_tcp_pose_base;
    in.tcp_speed_base = s.actual_tcp_speed_base;
    in.ft_raw_wrench = s.ft_raw_wrench;
    in.tool_accelerometer_m_per_s2 = s.tool_accelerometer_m_per_s2;
    in.gripper.width_m = s.gripper_width_m;
    in.gripper.moving = s.gripper_moving;
    in.gripper.object_detected = s.gripper_object_detected;
    r.status = controller.step(in, config.controller.safety.nominal_period_s, out);
    row.clear();
    trace::append_trace_row(row, {&in, &out, nullptr, nullptr});
    trace_file.write_row(row);
    if (r.status != ctl::StepStatus::kOk) break;
    backend.command_speedl(out.twist_base, out.accel_m_per_s2);
    if (out.gripper.close != close) {
      close = out.gripper.close;
      backend.command_gripper(close, out.gripper.force_N, out.gripper.speed_m_per_s);
    }
    backend.step_cycle();
  }
  // Settle like run_trial, then the physics' verdict.
  backend.command_stop(config.controller.safety.speedl_accel_m_per_s2);
  for (long k = 0; k < std::lround(config.trial.settle_time_s / kCyclePeriod_s); ++k)
    backend.step_cycle();
  r.releases = backend.releases();
  const World& w = backend.sim().world();
  for (int id = 0; id < w.truth().payload_count(); ++id)
    r.balanced.push_back(w.truth().resting_on_support(id));
  return r;
}

TEST(BulletBackend, RepresentativeTrialIsRunTrialBitForBit) {
  const std::string dir = test::fresh_dir("backend_representative");
  const TrialConfig config = load("paper_representative.json");  // ur5e sensor: noise too
  const TrialResult expected = run_trial(config, dir + "/run_trial.csv");
  const BackendRun got = run_backend(config, dir + "/backend.csv");
  ASSERT_EQ(expected.status, "ok");
  EXPECT_EQ(got.status, ctl::StepStatus::kDone);

  const trace::CsvTable a = trace::read_csv(dir + "/run_trial.csv");
  const trace::CsvTable b = trace::read_csv(dir + "/backend.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  // Every column but the simulation's ground truth and the hardware status, which only one
  // side writes.
  const std::size_t last = a.column("warnings");
  for (std::size_t i = 0; i < a.rows.size(); ++i)
    for (std::size_t c = 0; c <= last; ++c)
      ASSERT_EQ(a.rows[i][c], b.rows[i][c]) << "row " << i << " column " << a.header[c];
  EXPECT_EQ(got.releases, 1);
  ASSERT_EQ(got.balanced.size(), expected.layers.size());
}

TEST(BulletBackend, StackingAddsABlockAfterEachRelease) {
  const std::string dir = test::fresh_dir("backend_stacking");
  const TrialConfig config = load("paper_stacking.json");
  ASSERT_GT(config.controller.placement.layers, 1);
  const TrialResult expected = run_trial(config);
  const BackendRun got = run_backend(config, dir + "/backend.csv");
  EXPECT_EQ(got.status, ctl::StepStatus::kDone);
  EXPECT_EQ(got.releases, config.controller.placement.layers);
  ASSERT_EQ(got.balanced.size(), static_cast<std::size_t>(config.controller.placement.layers));
  ASSERT_EQ(expected.layers.size(), got.balanced.size());
  for (std::size_t i = 0; i < got.balanced.size(); ++i)
    EXPECT_EQ(got.balanced[i], expected.layers[i].balanced) << "layer " << i;
}

TEST(BulletBackend, TimestampsStepBy2msAndTheSnapshotIsTheSensorModels) {
  TrialConfig config = load("paper_representative.json");
  BulletBackend backend(config);
  EXPECT_EQ(backend.timestamp_s(), 0.0);
  const RobotSnapshot at_rest = backend.snapshot();
  EXPECT_NEAR(at_rest.actual_tcp_pose_base[2], config.controller.task.waypoints.start_m.z(), 1e-6);
  EXPECT_LT(at_rest.actual_tcp_speed_base.norm(), 1e-9);
  // ur5e preset: the reported wrench carries bias and noise, the truth does not.
  EXPECT_GT((at_rest.ft_raw_wrench - backend.sim().truth().wrench_sensor).norm(), 0.1);
  Vec6 twist = Vec6::Zero();
  twist[0] = 0.05;
  backend.command_speedl(twist, 1.0);
  for (int k = 1; k <= 200; ++k) {
    backend.step_cycle();
    ASSERT_EQ(backend.timestamp_s(), k * kCyclePeriod_s);
  }
  const RobotSnapshot moving = backend.snapshot();
  EXPECT_NEAR(moving.actual_tcp_speed_base[0], 0.05, 1e-3);
  EXPECT_EQ(moving.target_tcp_speed_base, twist);
  backend.command_stop(2.0);
  for (int k = 0; k < 50; ++k) backend.step_cycle();
  EXPECT_LT(backend.snapshot().actual_tcp_speed_base.head<3>().norm(), 1e-4);
}

TEST(BulletBackend, StepsThe2msServoCycleWhateverTheControllersPeriod) {
  // A 250 Hz controller: the robot still servos at 2 ms; RTDE decimates its stream for it.
  nlohmann::json j =
      config::read_json_file(std::string(WABENCH_SOURCE_DIR) + "/sweeps/paper_representative.json");
  j["controller"]["safety"]["nominal_period_s"] = 0.004;
  const TrialConfig config = trial_config_from_json(j);
  EXPECT_EQ(config.scene.control_period_s, 0.004);
  const BulletBackend backend(config);
  EXPECT_EQ(backend.sim().world().params().control_period_s, kCyclePeriod_s);
}

}  // namespace
}  // namespace wabench::harness
