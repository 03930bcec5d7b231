#include "robot/runner/runner.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "robot/rtde/client.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/runner/realtime.hpp"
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

// UR safety_mode names (RTDE guide).
std::string safety_mode_text(int mode) {
  static const char* const kNames[] = {"?",
                                       "normal",
                                       "reduced",
                                       "protective stop",
                                       "recovery",
                                       "safeguard stop",
                                       "system emergency stop",
                                       "robot emergency stop",
                                       "violation",
                                       "fault",
                                       "validate joint id",
                                       "undefined",
                                       "automatic mode safeguard stop",
                                       "system three position enabling stop"};
  const bool known = mode >= 1 && mode < static_cast<int>(std::size(kNames));
  return "safety_mode " + std::to_string(mode) + " (" + (known ? kNames[mode] : "unknown") + ")";
}

std::string vec3_text(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// Why check_input() stopped, with the values and the parameter that decided it.
std::string input_stop_text(StopReason reason, const controller::ControllerInput& in,
                            int safety_mode, const SafetyLimits& limits) {
  switch (reason) {
    case StopReason::kSafetyMode:
      return "the robot reports " + safety_mode_text(safety_mode);
    case StopReason::kWorkspace:
      return "TCP " + vec3_text(in.tcp_pose_base.head<3>()) + " m outside the workspace box " +
             vec3_text(limits.workspace_min_m) + " .. " + vec3_text(limits.workspace_max_m) +
             " m (runner.safety.workspace_min_m / workspace_max_m)";
    case StopReason::kForceLimit:
      return "|ft_raw force| " + std::to_string(in.ft_raw_wrench.head<3>().norm()) +
             " N above runner.safety.max_force_N = " + std::to_string(limits.max_force_N) +
             " N for " + std::to_string(limits.force_limit_samples) +
             " samples in a row (runner.safety.force_limit_samples)";
    default:
      return stop_reason_name(reason);
  }
}

}  // namespace

Ur5eRunner::Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
                       RunnerOptions options)
    : controller_params_(controller), params_(runner), options_(std::move(options)) {
  controller_params_.validate();
  params_.validate();
  log_ = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

RunResult Ur5eRunner::run() {
  using Clock = std::chrono::steady_clock;
  RunResult result;
  controller::WrenchAwareController controller(controller_params_);
  SafetySupervisor safety(params_.safety);
  const SafetyLimits& limits = params_.safety;
  const auto port = static_cast<std::uint16_t>(params_.rtde_port);

  // Setup: everything here throws before anything is commanded.
  std::unique_ptr<trace::CsvFile> trace_file;
  if (!options_.trace_path.empty())
    trace_file = std::make_unique<trace::CsvFile>(options_.trace_path, trace::trace_header());
  const std::string program = render_robot_program(params_);
  if (const std::string why = set_realtime_priority(options_.realtime_priority); !why.empty())
    log_("warning: " + why + "; the loop runs with normal scheduling");
  rtde::RtdeClient client;
  client.set_log_callback(
      [this](const rtde::TextMessage& m) { log_("robot [" + m.source + "]: " + m.message); });
  client.connect(params_.robot_host, port);
  const rtde::Recipe outputs = client.setup_outputs(params_.frequency_hz, output_recipe_names());
  const rtde::Recipe inputs = client.setup_inputs(input_recipe_names());
  client.start();
  {
    // Only now the program: a refused START leaves the robot untouched. Packages streamed
    // meanwhile wait in the socket (a few ms; the controller drops clients after seconds).
    rtde::TcpSocket script = rtde::TcpSocket::connect(
        params_.robot_host, static_cast<std::uint16_t>(params_.script_port), milliseconds(2000));
    script.send_all(
        rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(program.data()), program.size()),
        milliseconds(2000));
  }
  log_("robot program sent to " + params_.robot_host + ":" + std::to_string(params_.script_port));

  std::vector<rtde::Value> cmd = inputs.default_values();
  cmd[kMode] = static_cast<std::int32_t>(RobotMode::kStop);
  std::string row;
  std::vector<rtde::Value> values = outputs.default_values();
  controller::ControllerInput in;
  controller::ControllerOutput out;
  trace::RobotStatus status;
  CycleTiming timing;
  std::int32_t counter = 0;
  double first_timestamp = -1.0;
  double last_timestamp = -1.0;
  double gripper_command_time_s = -1.0;
  bool gripper_close = false;
  bool program_seen_running = false;
  bool stale_reported = false;
  long gap = 1;  // timestamp gap of the last package [cycles]
  const double nominal_dt = 1.0 / params_.frequency_hz;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(nominal_dt));
  const auto overdue_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(limits.package_timeout_s));
  const auto stop_timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(limits.stop_timeout_s));
  // The stream starts within a second of START; afterwards packages are due every period.
  Clock::time_point deadline = Clock::now() + std::chrono::seconds(1);
  Clock::time_point stop_began;

  const auto begin_stop = [&](StopReason reason, const std::string& message, double t) {
    if (result.reason != StopReason::kNone) return;
    result.reason = reason;
    result.message = message;
    result.stop_cycle = result.cycles;
    result.stop_timestamp_s = t;
    stop_began = Clock::now();
    log_(std::string("stopping (") + stop_reason_name(reason) + "): " + message);
  };
  const auto missing_text = [&](const char* how) {
    return std::to_string(safety.missed_in_a_row()) + " packages missing in a row (" + how +
           "); runner.safety.max_missed_packages = " + std::to_string(limits.max_missed_packages);
  };

  while (true) {
    bool arrived = false;
    try {
      arrived = client.receive_until(values, deadline);
    } catch (const rtde::Error& e) {
      begin_stop(StopReason::kDisconnected,
                 std::string("connection to the robot lost (") + e.what() +
                     "); nothing more can be commanded: the robot program's watchdog (" +
                     std::to_string(params_.watchdog_hz) + " Hz) stops the arm",
                 last_timestamp);
      break;
    }
    const Clock::time_point now = Clock::now();
    if (arrived) {
      deadline = now + overdue_after;
      timing.arrived = now;
    } else {
      deadline += period;
      if (safety.package_overdue() != StopReason::kNone)
        begin_stop(StopReason::kMissedDeadline, missing_text("overdue"),
                   last_timestamp + safety.missed_in_a_row() * nominal_dt);
    }
    if (stop_requested_.load()) begin_stop(StopReason::kSignal, "SIGINT/SIGTERM", last_timestamp);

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
      const auto runtime_state = std::get<std::uint32_t>(values[kRuntimeState]);
      const auto program_state = std::get<std::int32_t>(values[kProgramState]);
      const auto gripper_bits = std::get<std::int32_t>(values[kGripperStatus]);
      const double width = std::get<double>(values[kGripperWidth]);

      // Missing packages: a timestamp gap is exact; it replaces the overdue count.
      gap = last_timestamp < 0.0 ? 1 : std::lround((in.timestamp_s - last_timestamp) / nominal_dt);
      if (safety.package_arrived(gap) != StopReason::kNone)
        begin_stop(StopReason::kMissedDeadline,
                   missing_text(
                       ("skipped by the robot: timestamp gap of " + std::to_string(gap) + " cycles")
                           .c_str()),
                   in.timestamp_s);
      if (first_timestamp < 0.0) first_timestamp = in.timestamp_s;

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
        begin_stop(input_reason, input_stop_text(input_reason, in, status.safety_mode, limits),
                   in.timestamp_s);

      // The robot program: started (state 1 and playing), then still playing.
      constexpr std::uint32_t kPlaying = 2;
      if (!program_seen_running) {
        program_seen_running =
            runtime_state == kPlaying &&
            program_state != static_cast<std::int32_t>(ProgramState::kNotRunning);
        if (!program_seen_running && in.timestamp_s - first_timestamp > 2.0)
          begin_stop(StopReason::kProgramStopped,
                     "the robot program did not start within 2 s of the upload (Remote Control "
                     "mode? see the robot's log)",
                     in.timestamp_s);
      } else if (runtime_state != kPlaying) {
        begin_stop(StopReason::kProgramStopped,
                   "the robot program is no longer running (runtime_state " +
                       std::to_string(runtime_state) + ": 1 stopped, 4 paused)",
                   in.timestamp_s);
      }
      const bool stale_stop = program_state == static_cast<std::int32_t>(ProgramState::kStopped) &&
                              result.reason == StopReason::kNone && !options_.dry_run;
      if (stale_stop && !stale_reported)
        log_("warning: the robot program stopped the arm on a stale command counter (commands " +
             std::to_string(params_.stale_cycles) + " cycles late); it resumes when they return");
      stale_reported = stale_stop;

      const auto step = controller.step(in, dt, out);
      if (step == controller::StepStatus::kFault)
        begin_stop(StopReason::kControllerFault,
                   "controller fault: " + controller::describe_faults(out.diag.faults),
                   in.timestamp_s);
      if (step == controller::StepStatus::kDone)
        begin_stop(StopReason::kDone, "task done", in.timestamp_s);
      if (in.timestamp_s - first_timestamp > options_.max_duration_s)
        begin_stop(StopReason::kDone, "max_duration_s reached", in.timestamp_s);
      safety.clamp(out);
      timing.computed = Clock::now();
      if (trace_file) {
        row.clear();
        trace::append_trace_row(row, {&in, &out, nullptr, &status});
        trace_file->write_row(row);
      }
    }

    // Command once per package: speedl while running, stopl once a stop reason is set (or in a
    // dry run). While stopping, stopl goes out every iteration, packages or not.
    const bool stopping = result.reason != StopReason::kNone;
    if (arrived || stopping) {
      cmd[kCounter] = ++counter;
      cmd[kMode] = static_cast<std::int32_t>(stopping || options_.dry_run ? RobotMode::kStop
                                                                          : RobotMode::kSpeedl);
      for (std::size_t i = 0; i < 6; ++i)
        cmd[kTwist0 + i] = stopping || options_.dry_run ? 0.0 : out.twist_base[static_cast<int>(i)];
      cmd[kAccelIn] = stopping ? limits.stop_decel_m_per_s2 : out.accel_m_per_s2;
      if (!options_.dry_run && !stopping && out.gripper.close != gripper_close) {
        gripper_close = out.gripper.close;
        gripper_command_time_s = in.timestamp_s;
      }
      cmd[kGripperClose] = static_cast<std::int32_t>(gripper_close ? 1 : 0);
      cmd[kForce] = out.gripper.force_N;
      cmd[kSpeedIn] = out.gripper.speed_m_per_s;
      try {
        client.send(inputs, cmd);
      } catch (const rtde::Error& e) {
        begin_stop(StopReason::kDisconnected,
                   std::string("connection to the robot lost (") + e.what() +
                       "); the robot program's watchdog stops the arm",
                   last_timestamp);
        break;
      }
      if (arrived && options_.on_cycle) {
        timing.cycle = result.cycles;
        timing.timestamp_s = in.timestamp_s;
        timing.gap_cycles = gap;
        timing.sent = Clock::now();
        timing.counter_sent = counter;
        timing.echoed_counter = status.echoed_counter;
        options_.on_cycle(timing);
      }
    }

    if (stopping) {
      const bool still = arrived && in.tcp_speed_base.head<3>().norm() < limits.still_speed_m_per_s;
      if (still || Clock::now() - stop_began > stop_timeout) {
        result.arm_still = still;
        if (!still)
          log_("the arm was not seen still within runner.safety.stop_timeout_s = " +
               std::to_string(limits.stop_timeout_s) + " s");
        cmd[kCounter] = ++counter;
        cmd[kMode] = static_cast<std::int32_t>(RobotMode::kExit);
        try {
          client.send(inputs, cmd);
        } catch (const rtde::Error& e) {
          log_(std::string("while ending the robot program: ") + e.what());
        }
        break;
      }
    }
  }
  result.robot_time_s = last_timestamp;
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
