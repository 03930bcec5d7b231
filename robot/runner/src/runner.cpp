#include "robot/runner/runner.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "robot/gripper/robotiq_socket_gripper.hpp"
#include "robot/rtde/client.hpp"
#include "robot/rtde/fields.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/rtde/ur_status.hpp"
#include "robot/runner/realtime.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/runner/robot_program.hpp"
#include "robot/trace/trace_recorder.hpp"

namespace wabench::runner {
namespace {

using controller::Vec3;
using controller::Vec6;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// A connection lost this soon after the stream started is most likely the RTDE server restarting
// once while the controller boots.
constexpr double kBootRestartWindow_s = 5.0;
// The Robotiq socket client polls at 50 Hz: a state older than this means it stopped answering.
constexpr double kGripperStateMaxAge_s = 0.5;
constexpr const char* kBootRestartHint =
    "; a controller that booted less than about a minute ago restarts its RTDE server once: wait "
    "until it has booted fully, then start again";

Vec6 vec6(const std::array<double, 6>& a) {
  return Eigen::Map<const Vec6>(a.data());
}
Vec3 vec3(const std::array<double, 3>& a) {
  return Eigen::Map<const Vec3>(a.data());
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
      return "the robot reports " + rtde::describe_safety_mode(safety_mode);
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

std::string version_text(const rtde::ControllerVersion& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.bugfix) +
         " build " + std::to_string(v.build);
}

// Refuses a controller whose RTDE lacks a field the runner reads.
void check_version(const rtde::ControllerVersion& v) {
  const rtde::SoftwareVersion software{v.major, v.minor};
  for (const std::string& name : output_recipe_names()) {
    const auto spec = rtde::find_output_spec(name);
    if (spec && !rtde::available_in(*spec, software))
      throw SetupFailure("controller software " + version_text(v) + " has no RTDE field " + name +
                         " (from " + std::to_string(spec->since.major) + "." +
                         std::to_string(spec->since.minor) +
                         " on): the runner needs it; update the robot's software");
  }
}

}  // namespace

Ur5eRunner::Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
                       RunnerOptions options)
    : controller_params_(controller), params_(runner), options_(std::move(options)) {
  controller_params_.validate();
  params_.validate();
  output_rate_hz_ = check_control_period(params_, controller_params_);
  log_ = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

RunResult Ur5eRunner::run() {
  RunResult result;
  controller::WrenchAwareController controller(controller_params_);
  SafetySupervisor safety(params_.safety);
  const SafetyLimits& limits = params_.safety;
  const double period_s = controller_params_.safety.nominal_period_s;

  // Setup: everything here throws SetupFailure before anything is commanded.
  std::unique_ptr<trace::TraceRecorder> trace;
  rtde::RtdeClient client;
  rtde::Recipe outputs;
  rtde::Recipe inputs;
  OutputFields out_fields;
  InputFields in_fields;
  std::unique_ptr<gripper::RobotiqSocketGripper> robotiq;
  bool connected = false;
  try {
    if (!options_.trace_path.empty())
      trace = std::make_unique<trace::TraceRecorder>(
          options_.trace_path, options_.trace_buffer_rows, std::chrono::milliseconds(10),
          options_.timings_path);
    const std::string program = render_robot_program(params_);
    if (const std::string why = set_realtime_priority(options_.realtime_priority); !why.empty())
      log_("warning: " + why + "; the loop runs with normal scheduling");
    client.set_log_callback(
        [this](const rtde::TextMessage& m) { log_("robot [" + m.source + "]: " + m.message); });
    client.connect(params_.robot_host, static_cast<std::uint16_t>(params_.rtde_port));
    connected = true;
    const rtde::ControllerVersion version = client.controller_version();
    result.controller_version = version_text(version);
    log_("controller software " + result.controller_version);
    check_version(version);
    outputs = client.setup_outputs(output_rate_hz_, output_recipe_names());
    inputs = client.setup_inputs(input_recipe_names());
    out_fields = bind_outputs(outputs);
    in_fields = bind_inputs(inputs);
    if (params_.gripper.interface == GripperInterface::kRobotiqSocket) {
      // Activates an inactive gripper (its fingers stroke once); the arm has not moved.
      gripper::RobotiqSocketOptions o;
      o.host =
          params_.gripper.socket_host.empty() ? params_.robot_host : params_.gripper.socket_host;
      o.port = static_cast<std::uint16_t>(params_.gripper.socket_port);
      robotiq = std::make_unique<gripper::RobotiqSocketGripper>(o);
      log_("Robotiq gripper at " + o.host + ":" + std::to_string(o.port) + " active");
    }
    client.start();
    // Only now the program: a refused START leaves the robot untouched. Packages streamed
    // meanwhile wait in the socket (a few ms; the controller drops clients after seconds).
    rtde::TcpSocket script = rtde::TcpSocket::connect(
        params_.robot_host, static_cast<std::uint16_t>(params_.script_port), milliseconds(2000));
    script.send_all(
        rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(program.data()), program.size()),
        milliseconds(2000));
  } catch (const SetupFailure&) {
    throw;
  } catch (const rtde::SocketError& e) {
    throw SetupFailure(std::string(e.what()) + (connected ? kBootRestartHint : ""));
  } catch (const std::exception& e) {
    throw SetupFailure(e.what());
  }
  log_("robot program sent to " + params_.robot_host + ":" + std::to_string(params_.script_port));

  std::vector<rtde::Value> cmd = inputs.default_values();
  in_fields.mode.set(cmd, static_cast<std::int32_t>(RobotMode::kStop));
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
  bool command_sent = false;
  bool row_pending = false;  // process_package() ran; its trace row waits for the send
  bool trace_refused = false;
  long gap = 1;  // timestamp gap of the last package [periods]
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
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
  const auto lost_connection = [&](const std::exception& e) {
    const bool early =
        first_timestamp < 0.0 || last_timestamp - first_timestamp < kBootRestartWindow_s;
    begin_stop(StopReason::kDisconnected,
               std::string("connection to the robot lost (") + e.what() +
                   "); nothing more can be commanded: the robot program's watchdog (" +
                   std::to_string(params_.watchdog_hz) + " Hz) stops the arm" +
                   (early ? kBootRestartHint : ""),
               last_timestamp);
  };
  const auto loop_error = [&](const std::exception& e) {
    begin_stop(StopReason::kInternalError,
               std::string("unexpected error in the control loop: ") + e.what(), last_timestamp);
  };
  const auto missing_text = [&](const char* how) {
    return std::to_string(safety.missed_in_a_row()) + " packages missing in a row (" + how +
           "); runner.safety.max_missed_packages = " + std::to_string(limits.max_missed_packages);
  };

  // One received package: inputs, safety, the controller step, the trace row.
  const auto process_package = [&]() {
    ++result.cycles;
    in.timestamp_s = out_fields.timestamp.get(values);
    in.q_rad = vec6(out_fields.q.get(values));
    in.qd_rad_per_s = vec6(out_fields.qd.get(values));
    in.tcp_pose_base = vec6(out_fields.tcp_pose.get(values));
    in.tcp_speed_base = vec6(out_fields.tcp_speed.get(values));
    in.ft_raw_wrench = vec6(out_fields.ft_raw_wrench.get(values));
    in.tool_accelerometer_m_per_s2 = vec3(out_fields.tool_accelerometer.get(values));
    status.robot_mode = out_fields.robot_mode.get(values);
    status.safety_mode = out_fields.safety_mode.get(values);
    status.speed_scaling = out_fields.speed_scaling.get(values);
    status.echoed_counter = out_fields.echoed_counter.get(values);
    const std::uint32_t runtime_state = out_fields.runtime_state.get(values);
    const std::int32_t program_state = out_fields.program_state.get(values);
    const std::int32_t gripper_bits = out_fields.gripper_status.get(values);
    const double width = out_fields.gripper_width.get(values);

    // Missing packages: a timestamp gap is exact; it replaces the overdue count.
    gap = last_timestamp < 0.0 ? 1 : std::lround((in.timestamp_s - last_timestamp) / period_s);
    if (safety.package_arrived(gap) != StopReason::kNone)
      begin_stop(
          StopReason::kMissedDeadline,
          missing_text(("skipped by the robot: timestamp gap of " + std::to_string(gap) + " cycles")
                           .c_str()),
          in.timestamp_s);
    if (first_timestamp < 0.0) first_timestamp = in.timestamp_s;

    if (robotiq) {
      const gripper::GripperFeedback g = robotiq->state();
      if (!g.connected)
        begin_stop(StopReason::kGripper,
                   "the Robotiq gripper's connection is lost: " + robotiq->last_error(),
                   in.timestamp_s);
      else if (g.fault != 0)
        begin_stop(StopReason::kGripper,
                   "the Robotiq gripper reports fault FLT " + std::to_string(g.fault),
                   in.timestamp_s);
      else if (g.age_s > kGripperStateMaxAge_s)
        begin_stop(StopReason::kGripper,
                   "the Robotiq gripper's state is " + std::to_string(g.age_s) + " s old",
                   in.timestamp_s);
      in.gripper.moving = g.moving;
      in.gripper.object_detected = g.object_detected;
      in.gripper.width_m = g.width_m;
    } else if (params_.gripper.interface == GripperInterface::kToolDigitalOutput) {
      // No feedback: assume the fingers travel for assumed_travel_s after a command.
      const bool moving = gripper_command_time_s >= 0.0 && in.timestamp_s - gripper_command_time_s <
                                                               params_.gripper.assumed_travel_s;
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

    const double dt = last_timestamp < 0.0 ? period_s : in.timestamp_s - last_timestamp;
    last_timestamp = in.timestamp_s;
    const StopReason input_reason = safety.check_input(in, status.safety_mode);
    if (input_reason != StopReason::kNone)
      begin_stop(input_reason, input_stop_text(input_reason, in, status.safety_mode, limits),
                 in.timestamp_s);

    // The robot program: started (playing, and it reported a state), then still playing.
    const bool playing = runtime_state == rtde::code(rtde::RuntimeState::kPlaying);
    if (!program_seen_running) {
      program_seen_running =
          playing && program_state != static_cast<std::int32_t>(ProgramState::kNotRunning);
      if (!program_seen_running &&
          in.timestamp_s - first_timestamp > params_.program_start_timeout_s)
        begin_stop(StopReason::kProgramStopped,
                   "the robot program did not start within runner.program_start_timeout_s = " +
                       std::to_string(params_.program_start_timeout_s) +
                       " s of the upload (Remote Control mode? an inactive gripper activating? "
                       "see the robot's log)",
                   in.timestamp_s);
    } else if (!playing) {
      begin_stop(StopReason::kProgramStopped,
                 "the robot program is no longer running (" +
                     rtde::describe_runtime_state(runtime_state) + ")",
                 in.timestamp_s);
    }
    const bool stale_stop = program_state == static_cast<std::int32_t>(ProgramState::kStopped) &&
                            result.reason == StopReason::kNone && !options_.dry_run;
    if (stale_stop && !stale_reported)
      log_("warning: the robot program stopped the arm on a stale command counter (commands " +
           std::to_string(params_.stale_cycles) + " cycles late); it resumes when they return");
    stale_reported = stale_stop;

    // Until the robot program executes commands the controller is held at its first step, so
    // its virtual state does not run ahead of an arm that cannot follow yet.
    if (!program_seen_running) controller.reset();
    status.program_running = program_seen_running;
    const auto step = controller.step(in, dt, out);
    result.missed_periods = out.diag.missed_periods;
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
    row_pending = true;
  };

  // The cycle's trace row, once its command went out.
  const auto record_row = [&]() {
    row_pending = false;
    // After a refused row the trace ends there: a later row would leave a hole in it.
    if (!trace || trace_refused) return;
    trace::CycleStamp stamp;
    stamp.cycle = timing.cycle;
    stamp.timestamp_s = timing.timestamp_s;
    stamp.gap_cycles = timing.gap_cycles;
    stamp.compute_s = std::chrono::duration<double>(timing.computed - timing.arrived).count();
    stamp.send_s = std::chrono::duration<double>(timing.sent - timing.arrived).count();
    stamp.counter_sent = timing.counter_sent;
    stamp.echoed_counter = timing.echoed_counter;
    trace_refused = !trace->failed() && !trace->push(in, out, status, stamp);
    if (trace_refused)
      begin_stop(StopReason::kTrace,
                 "the trace writer fell behind: its ring of " + std::to_string(trace->capacity()) +
                     " rows is full (a slow disk?); stopping rather than dropping rows",
                 in.timestamp_s);
    if (trace->failed())
      begin_stop(StopReason::kTrace, "the trace cannot be written: " + trace->error(),
                 in.timestamp_s);
  };

  // The command of this cycle: speedl while running, stopl once a stop reason is set (or in a
  // dry run), with a new counter value.
  const auto fill_command = [&](bool stopping) {
    const bool halt = stopping || options_.dry_run || !program_seen_running;
    in_fields.counter.set(cmd, ++counter);
    in_fields.mode.set(cmd,
                       static_cast<std::int32_t>(halt ? RobotMode::kStop : RobotMode::kSpeedl));
    for (std::size_t i = 0; i < 6; ++i)
      in_fields.twist[i].set(cmd, halt ? 0.0 : out.twist_base[static_cast<int>(i)]);
    in_fields.accel.set(cmd, stopping ? limits.stop_decel_m_per_s2 : out.accel_m_per_s2);
    if (!options_.dry_run && !stopping && out.gripper.close != gripper_close) {
      gripper_close = out.gripper.close;
      gripper_command_time_s = in.timestamp_s;
      if (robotiq) robotiq->command(gripper_close, out.gripper.force_N, out.gripper.speed_m_per_s);
    }
    in_fields.gripper_close.set(cmd, static_cast<std::int32_t>(gripper_close ? 1 : 0));
    in_fields.grip_force.set(cmd, out.gripper.force_N);
    in_fields.finger_speed.set(cmd, out.gripper.speed_m_per_s);
  };

  while (true) {
    bool arrived = false;
    try {
      arrived = client.receive_until(values, deadline);
    } catch (const rtde::Error& e) {
      lost_connection(e);
      break;
    }
    bool resend = false;
    try {
      const Clock::time_point now = Clock::now();
      if (arrived) {
        deadline = now + overdue_after;
        timing.arrived = now;
      } else {
        deadline += period;
        if (safety.package_overdue() != StopReason::kNone)
          begin_stop(StopReason::kMissedDeadline, missing_text("overdue"),
                     last_timestamp + safety.missed_in_a_row() * period_s);
        // The last command again, same counter: the watchdog sees the runner alive, the robot
        // program's stale-counter check does not.
        resend = command_sent;
      }
      if (stop_requested_.load()) begin_stop(StopReason::kSignal, "SIGINT/SIGTERM", last_timestamp);
      row_pending = false;
      if (arrived) process_package();
    } catch (const std::exception& e) {
      loop_error(e);
    }

    // While stopping, stopl goes out every iteration, packages or not.
    const bool stopping = result.reason != StopReason::kNone;
    if (arrived || stopping || resend) {
      if (arrived || stopping) {
        fill_command(stopping);
      } else {
        ++result.resent_commands;
      }
      try {
        client.send(inputs, cmd);
        command_sent = true;
        timing.sent = Clock::now();
      } catch (const rtde::Error& e) {
        lost_connection(e);
        break;
      } catch (const std::exception& e) {
        // Nothing can carry a stop without a command package: leave it to the watchdog.
        begin_stop(StopReason::kInternalError,
                   std::string("cannot send the command package (") + e.what() +
                       "); the robot program's watchdog stops the arm",
                   last_timestamp);
        break;
      }
      if (arrived) {
        timing.cycle = result.cycles;
        timing.timestamp_s = in.timestamp_s;
        timing.gap_cycles = gap;
        timing.counter_sent = counter;
        timing.echoed_counter = status.echoed_counter;
      }
      if (row_pending) {
        try {
          record_row();
        } catch (const std::exception& e) {
          loop_error(e);
        }
      }
      if (arrived && options_.on_cycle) {
        try {
          options_.on_cycle(timing);
        } catch (const std::exception& e) {
          loop_error(e);
        }
      }
    }

    if (stopping) {
      const bool still = arrived && in.tcp_speed_base.head<3>().norm() < limits.still_speed_m_per_s;
      if (still || Clock::now() - stop_began > stop_timeout) {
        result.arm_still = still;
        if (!still)
          log_("the arm was not seen still within runner.safety.stop_timeout_s = " +
               std::to_string(limits.stop_timeout_s) + " s");
        in_fields.counter.set(cmd, ++counter);
        in_fields.mode.set(cmd, static_cast<std::int32_t>(RobotMode::kExit));
        try {
          client.send(inputs, cmd);
        } catch (const std::exception& e) {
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
  if (trace) {
    trace->flush();
    result.trace_high_water = trace->high_water();
    if (trace->failed()) log_("trace " + trace->path() + ": " + trace->error());
  }
  if (result.missed_periods > 0)
    log_(std::to_string(result.missed_periods) + " control periods missed (timestamp gaps)");
  return result;
}

}  // namespace wabench::runner
