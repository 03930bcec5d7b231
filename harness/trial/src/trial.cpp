#include "harness/trial/trial.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <memory>

#include "controller/controller.hpp"
#include "harness/trial/simulated_ur5e.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::harness {
namespace {

namespace ctl = controller;

// The rotation angle [deg] and translation [m] of the block relative to the pads since `ref`.
void slip_since(const Eigen::Isometry3d& ref, const Eigen::Isometry3d& now, double& rot_deg,
                double& trans_m) {
  const Eigen::Isometry3d d = ref.inverse() * now;
  rot_deg = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / M_PI;
  trans_m = d.translation().norm();
}

// The payload's motion in the grasp, the simulation's truth: since the pads closed on it, and
// since the controller locked its CoM estimate (a turn after the lock is not in the estimate).
class GraspMotion {
 public:
  void fill(const PayloadTruth& p, bool com_locked, trace::TraceTruth& tt) {
    if (tt.payload_held && !was_held_) grasp_ref_ = p.T_pads_block;
    if (tt.payload_held)
      slip_since(grasp_ref_, p.T_pads_block, tt.slip_rotation_deg, tt.slip_translation_m);
    if (tt.payload_held && com_locked && !was_locked_) lock_ref_ = p.T_pads_block;
    was_locked_ = tt.payload_held && com_locked;
    if (was_locked_) {
      double after_lock_m = 0.0;
      slip_since(lock_ref_, p.T_pads_block, tt.slip_rotation_after_lock_deg, after_lock_m);
    }
    was_held_ = tt.payload_held;
  }
  /// A new block: nothing held yet.
  void next_payload() { was_held_ = was_locked_ = false; }

 private:
  Eigen::Isometry3d grasp_ref_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d lock_ref_ = Eigen::Isometry3d::Identity();
  bool was_held_ = false;
  bool was_locked_ = false;
};

}  // namespace

std::string trial_status(controller::StepStatus last, const controller::ControllerDiagnostics& d) {
  if (last == ctl::StepStatus::kFault) {
    if (d.faults & ctl::fault::kPayloadSlipping) return "payload_slipping";
    if (d.faults & ctl::fault::kPayloadLost) return "payload_dropped";
    if (d.faults & ctl::fault::kSegmentTimeout) return "timeout";
    return "fault:" + ctl::describe_faults(d.faults);
  }
  if (last != ctl::StepStatus::kDone) return "timeout";
  if (d.warnings & ctl::warning::kGripInsufficient) return "grip_insufficient";
  if (d.warnings & ctl::warning::kComUnobservable) return "estimate_unobservable";
  return "ok";
}

TrialResult run_trial(const TrialConfig& config, const std::string& trace_path) {
  ctl::WrenchAwareController controller(config.controller);
  return run_trial(config, controller, trace_path);
}

TrialResult run_trial(const TrialConfig& config, controller::CycleController& controller,
                      const std::string& trace_path) {
  TrialResult result;
  SimulatedUr5e sim(config);
  World& world = sim.world();
  TrialMetrics metrics(config.controller, sim.scene().bar_center_xy_base_m.x());

  std::unique_ptr<trace::CsvFile> trace_file;
  if (!trace_path.empty())
    trace_file = std::make_unique<trace::CsvFile>(trace_path, trace::trace_header());
  // Rows go out in blocks of whole rows: one write per 64 kB instead of one per row.
  trace::TraceRowWriter row_writer;  // one per trace: fields that repeat are not formatted again

  const double dt = config.controller.safety.nominal_period_s;
  const long steps_per_control = std::lround(dt / sim.scene().physics_dt_s);
  std::deque<ctl::ControllerOutput> pipeline;  // command latency
  ctl::ControllerInput in;
  ctl::ControllerOutput out;
  GraspMotion grasp_motion;
  int layer_seen = 0;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  const long max_steps = std::lround(config.trial.max_time_s / dt);

  using Clock = std::chrono::steady_clock;
  Clock::time_point step_start = Clock::now();
  for (long k = 0; k < max_steps; ++k) {
    // What the robot reports now, through the sensor model.
    sim.sense(in);
    const SensorTruth& truth = sim.truth();

    status = controller.step(in, dt, out);
    ++result.control_steps;

    // Ground truth for metrics and trace: the block of the current layer.
    const PayloadTruth p = world.truth().payload_truth(layer_seen);
    trace::TraceTruth tt;
    tt.payload_mass_kg = p.mass_kg;
    tt.payload_com_base_m = p.com_base_m;
    tt.com_from_tcp_base_m = p.com_base_m - world.tcp_pose_base().translation();
    tt.wrench_sensor = truth.wrench_sensor;
    tt.payload_held = world.truth().held_payload() == layer_seen;
    grasp_motion.fill(p, out.diag.com.locked, tt);
    metrics.add(out, world.tcp_pose_base().translation(), tt);
    if (trace_file) {
      row_writer.append_row({&in, &out, &tt, nullptr});
      if (row_writer.block().size() >= (1u << 16)) {
        trace_file->write_lines(row_writer.block());
        row_writer.clear_block();
      }
    }
    if (out.diag.layer != layer_seen) {
      // The next object of a stack: a fresh block at the pick location.
      layer_seen = out.diag.layer;
      sim.add_layer_object(layer_seen);
      grasp_motion.next_payload();
    }
    if (status != ctl::StepStatus::kOk) break;

    pipeline.push_back(out);
    if (static_cast<int>(pipeline.size()) > config.trial.command_latency_cycles) {
      const auto& cmd = pipeline.front();
      world.set_speedl(cmd.twist_base, cmd.accel_m_per_s2);
      world.set_gripper(cmd.gripper.close, cmd.gripper.force_N);
      pipeline.pop_front();
    }
    world.step_control();
    result.physics_steps += steps_per_control;
    const Clock::time_point now = Clock::now();
    result.phase_wall_s[static_cast<std::size_t>(out.diag.phase)] +=
        std::chrono::duration<double>(now - step_start).count();
    ++result.phase_steps[static_cast<std::size_t>(out.diag.phase)];
    step_start = now;
  }

  if (trace_file && !row_writer.block().empty()) trace_file->write_lines(row_writer.block());

  // Let the placed object settle, arm still, then ask the physics.
  world.set_speedl(ctl::Vec6::Zero(), config.controller.safety.speedl_accel_m_per_s2);
  const long settle_steps = std::lround(config.trial.settle_time_s / dt);
  const Clock::time_point settle_start = Clock::now();
  for (long k = 0; k < settle_steps; ++k) {
    world.step_control();
    result.physics_steps += steps_per_control;
  }
  result.settle_wall_s = std::chrono::duration<double>(Clock::now() - settle_start).count();
  for (int id = 0; id < world.truth().payload_count(); ++id) {
    metrics.set_outcome(id, world.truth().resting_on_support(id),
                        world.truth().payload_truth(id).com_base_m.x());
  }
  result.metrics = metrics.finish();
  result.layers = metrics.layers();
  result.sim_time_s = world.time_s();

  result.status = trial_status(status, out.diag);
  return result;
}

}  // namespace wabench::harness
