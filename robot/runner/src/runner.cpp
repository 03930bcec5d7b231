#include "robot/runner/runner.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "robot/rtde/client.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/runner/robot_program.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::runner {
namespace {

using controller::Vec3;
using controller::Vec6;
using std::chrono::milliseconds;

Vec6 vec6(const rtde::Value& v) {
  const auto& a = std::get<std::array<double, 6>>(v);
  return Eigen::Map<const Vec6>(a.data());
}
Vec3 vec3(const rtde::Value& v) {
  const auto& a = std::get<std::array<double, 3>>(v);
  return Eigen::Map<const Vec3>(a.data());
}

// Positions of the output recipe fields, in register_map.cpp's order.
enum Out : std::size_t {
  kTimestamp,
  kQ,
  kQd,
  kPose,
  kSpeed,
  kWrench,
  kAccel,
  kRobotMode,
  kSafetyMode,
  kRuntimeState,
  kSpeedScaling,
  kEcho,
  kProgramState,
  kGripperStatus,
  kGripperWidth
};
// Positions of the input recipe fields.
enum In : std::size_t {
  kCounter,
  kMode,
  kGripperClose,
  kTwist0,
  kAccelIn = kTwist0 + 6,
  kForce,
  kSpeedIn
};

}  // namespace

Ur5eRunner::Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
                       RunnerOptions options)
    : controller_params_(controller), params_(runner), options_(std::move(options)) {
  controller_params_.validate();
  params_.validate();
  log_ = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

RunResult Ur5eRunner::run() {
  RunResult result;
  controller::WrenchAwareController controller(controller_params_);
  SafetySupervisor safety(params_.safety);
  const auto port = static_cast<std::uint16_t>(params_.rtde_port);

  // Setup: everything here throws before anything moves.
  rtde::RtdeClient client;
  client.set_log_callback(
      [this](const rtde::TextMessage& m) { log_("robot [" + m.source + "]: " + m.message); });
  client.connect(params_.robot_host, port);
  const rtde::Recipe outputs = client.setup_outputs(params_.frequency_hz, output_recipe_names());
  const rtde::Recipe inputs = client.setup_inputs(input_recipe_names());
  const std::string program = render_robot_program(params_);
  {
    rtde::TcpSocket script = rtde::TcpSocket::connect(
        params_.robot_host, static_cast<std::uint16_t>(params_.script_port), milliseconds(2000));
    script.send_all(
        rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(program.data()), program.size()),
        milliseconds(2000));
  }
  log_("robot program sent to " + params_.robot_host + ":" + std::to_string(params_.script_port));

  std::vector<rtde::Value> cmd = inputs.default_values();
  cmd[kMode] = static_cast<std::int32_t>(RobotMode::kStop);
  client.start();

  std::unique_ptr<trace::CsvFile> trace_file;
  if (!options_.trace_path.empty())
    trace_file = std::make_unique<trace::CsvFile>(options_.trace_path, trace::trace_header());
  std::string row;

  std::vector<rtde::Value> values = outputs.default_values();
  controller::ControllerInput in;
  controller::ControllerOutput out;
  trace::RobotStatus status;
  std::int32_t counter = 0;
  double last_timestamp = -1.0;
  double stop_started_s = -1.0;
  double gripper_command_time_s = -1.0;
  bool gripper_close = false;
  const double nominal_dt = 1.0 / params_.frequency_hz;
  const auto timeout = std::chrono::duration_cast<milliseconds>(
      std::chrono::duration<double>(params_.safety.package_timeout_s));

  const auto begin_stop = [&](StopReason reason, const std::string& message) {
    if (result.reason != StopReason::kNone) return;
    result.reason = reason;
    result.message = message;
    result.stop_cycle = result.cycles;
    stop_started_s = in.timestamp_s;
    log_(std::string("stopping: ") + stop_reason_name(reason) + ": " + message);
  };

  while (true) {
    bool arrived = false;
    try {
      arrived = client.receive(values, timeout > milliseconds(0) ? timeout : milliseconds(1));
    } catch (const rtde::Error& e) {
      begin_stop(StopReason::kDisconnected, e.what());
      break;  // nothing can be commanded any more; the robot's watchdog stops the arm
    }
    if (safety.count_package(arrived) != StopReason::kNone)
      begin_stop(StopReason::kMissedDeadline,
                 std::to_string(safety.missed_in_a_row()) + " packages missed in a row");
    if (stop_requested_.load()) begin_stop(StopReason::kSignal, "SIGINT/SIGTERM");

    if (arrived) {
      ++result.cycles;
      in.timestamp_s = std::get<double>(values[kTimestamp]);
      in.q_rad = vec6(values[kQ]);
      in.qd_rad_per_s = vec6(values[kQd]);
      in.tcp_pose_base = vec6(values[kPose]);
      in.tcp_speed_base = vec6(values[kSpeed]);
      in.ft_raw_wrench = vec6(values[kWrench]);
      in.tool_accelerometer_m_per_s2 = vec3(values[kAccel]);
      status.robot_mode = std::get<std::int32_t>(values[kRobotMode]);
      status.safety_mode = std::get<std::int32_t>(values[kSafetyMode]);
      status.speed_scaling = std::get<double>(values[kSpeedScaling]);
      status.echoed_counter = std::get<std::int32_t>(values[kEcho]);
      const auto program_state = std::get<std::int32_t>(values[kProgramState]);
      const auto gripper_bits = std::get<std::int32_t>(values[kGripperStatus]);
      const double width = std::get<double>(values[kGripperWidth]);
      if (params_.gripper.interface == GripperInterface::kToolDigitalOutput) {
        // No feedback: assume the fingers travel for assumed_travel_s after a command.
        const bool moving =
            gripper_command_time_s >= 0.0 &&
            in.timestamp_s - gripper_command_time_s < params_.gripper.assumed_travel_s;
        in.gripper.moving = moving;
        in.gripper.object_detected = gripper_close && !moving;
        in.gripper.width_m = gripper_close ? 0.0 : 0.14;
      } else {
        in.gripper.moving = (gripper_bits & 1) != 0;
        in.gripper.object_detected = (gripper_bits & 2) != 0;
        in.gripper.width_m = width;
      }
      if (status.speed_scaling < 1.0 && result.cycles % 500 == 1)
        log_("speed_scaling " + std::to_string(status.speed_scaling) +
             ": the arm moves slower than commanded");

      const double dt = last_timestamp < 0.0 ? nominal_dt : in.timestamp_s - last_timestamp;
      last_timestamp = in.timestamp_s;
      const StopReason input_reason = safety.check_input(in, status.safety_mode);
      if (input_reason != StopReason::kNone)
        begin_stop(input_reason, std::string("safety_mode ") + std::to_string(status.safety_mode));
      if (program_state == static_cast<std::int32_t>(ProgramState::kNotRunning) &&
          result.cycles > 1000)
        begin_stop(StopReason::kControllerFault, "the robot program did not start");

      const auto step = controller.step(in, dt, out);
      if (step == controller::StepStatus::kFault)
        begin_stop(StopReason::kControllerFault, controller::describe_faults(out.diag.faults));
      if (step == controller::StepStatus::kDone) begin_stop(StopReason::kDone, "task done");
      if (in.timestamp_s > options_.max_duration_s && result.reason == StopReason::kNone)
        begin_stop(StopReason::kDone, "max_duration_s reached");
      safety.clamp(out);
      if (trace_file) {
        row.clear();
        trace::append_trace_row(row, {&in, &out, nullptr, &status});
        trace_file->write_row(row);
      }
    }

    // Command: speedl while running, stopl once a stop reason is set (or in a dry run).
    const bool stopping = result.reason != StopReason::kNone;
    cmd[kCounter] = ++counter;
    cmd[kMode] = static_cast<std::int32_t>(stopping || options_.dry_run ? RobotMode::kStop
                                                                        : RobotMode::kSpeedl);
    for (std::size_t i = 0; i < 6; ++i)
      cmd[kTwist0 + i] = stopping || options_.dry_run ? 0.0 : out.twist_base[static_cast<int>(i)];
    cmd[kAccelIn] = stopping ? params_.safety.stop_decel_m_per_s2 : out.accel_m_per_s2;
    if (!options_.dry_run && out.gripper.close != gripper_close) {
      gripper_close = out.gripper.close;
      gripper_command_time_s = in.timestamp_s;
    }
    cmd[kGripperClose] = static_cast<std::int32_t>(gripper_close ? 1 : 0);
    cmd[kForce] = out.gripper.force_N;
    cmd[kSpeedIn] = out.gripper.speed_m_per_s;
    try {
      client.send(inputs, cmd);
    } catch (const rtde::Error& e) {
      begin_stop(StopReason::kDisconnected, e.what());
      break;
    }

    if (stopping && arrived) {
      const bool still = in.tcp_speed_base.head<3>().norm() < params_.safety.still_speed_m_per_s;
      if (still || in.timestamp_s - stop_started_s > params_.safety.stop_timeout_s) {
        result.arm_still = still;
        cmd[kCounter] = ++counter;
        cmd[kMode] = static_cast<std::int32_t>(RobotMode::kExit);
        client.send(inputs, cmd);
        break;
      }
    }
  }
  result.robot_time_s = in.timestamp_s;
  try {
    if (client.is_connected()) {
      client.pause();
      client.disconnect();
    }
  } catch (const rtde::Error& e) {
    log_(std::string("while disconnecting: ") + e.what());
  }
  return result;
}

}  // namespace wabench::runner
