#include "control_cycle.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include "robot/rtde/error.hpp"
#include "robot/rtde/ur_status.hpp"

namespace wabench::runner {
namespace {

using controller::Vec3;
using controller::Vec6;

// A connection lost this soon after the stream started is most likely the RTDE server restarting
// once while the controller boots.
constexpr double kBootRestartWindow_s = 5.0;
// The Robotiq socket client polls at 50 Hz: a state older than this means it stopped answering.
constexpr double kGripperStateMaxAge_s = 0.5;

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

template <typename Duration>
std::chrono::steady_clock::duration clock_duration(Duration d) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(d);
}

}  // namespace

// The package fields that are neither controller input nor trace status.
struct ControlCycle::RawStatus {
  std::uint32_t runtime_state = 0;
  std::int32_t program_state = 0;
  std::int32_t gripper_bits = 0;
  double gripper_width_m = 0.0;
};

ControlCycle::ControlCycle(const RunnerContext& context, CycleParts parts)
    : params_(context.params),
      options_(context.options),
      log_(context.log),
      stop_requested_(context.stop_requested),
      limits_(context.params.safety),
      period_s_(context.period_s),
      controller_(parts.controller),
      safety_(parts.safety),
      link_(parts.link),
      result_(parts.result),
      cmd_(parts.link.inputs.default_values()),
      values_(parts.link.outputs.default_values()),
      period_(clock_duration(std::chrono::duration<double>(period_s_))),
      cycles_per_second_(std::max(1L, std::lround(1.0 / period_s_))),
      overdue_after_(clock_duration(std::chrono::duration<double>(limits_.package_timeout_s))),
      stop_timeout_(clock_duration(std::chrono::duration<double>(limits_.stop_timeout_s))) {
  link_.in_fields.mode.set(cmd_, static_cast<std::int32_t>(RobotMode::kStop));
  // The stream starts within a second of START; afterwards packages are due every period.
  deadline_ = Clock::now() + std::chrono::seconds(1);
}

bool ControlCycle::run_once() {
  bool arrived = false;
  try {
    arrived = link_.client.receive_until(values_, deadline_);
  } catch (const rtde::Error& e) {
    lost_connection(e);
    return false;
  }
  const bool resend = on_receive(arrived);

  // While stopping, stopl goes out every iteration, packages or not.
  const bool stopping = result_.reason != StopReason::kNone;
  if (arrived || stopping || resend) {
    if (arrived || stopping) {
      fill_command(stopping);
    } else {
      ++result_.resent_commands;
    }
    if (!send_command()) return false;
    after_send(arrived);
  }
  if (stopping && stop_settled(arrived)) {
    end_program();
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Read, safety, controller

// The package (or its deadline passed); true when the last command is to be sent again.
bool ControlCycle::on_receive(bool arrived) {
  bool resend = false;
  try {
    const Clock::time_point now = Clock::now();
    if (arrived) {
      deadline_ = now + overdue_after_;
      timing_.arrived = now;
    } else {
      deadline_ += period_;
      if (safety_.package_overdue() != StopReason::kNone)
        begin_stop(StopReason::kMissedDeadline, missing_text("overdue"),
                   last_timestamp_ + safety_.missed_in_a_row() * period_s_);
      // The last command again, same counter: the watchdog sees the runner alive, the robot
      // program's stale-counter check does not.
      resend = command_sent_;
    }
    if (stop_requested_.load()) begin_stop(StopReason::kSignal, "SIGINT/SIGTERM", last_timestamp_);
    row_pending_ = false;
    if (arrived) process_package();
  } catch (const std::exception& e) {
    loop_error(e);
  }
  return resend;
}

// One received package: inputs, safety, the controller step; its trace row waits for the send.
void ControlCycle::process_package() {
  ++result_.cycles;
  const RawStatus raw = read_package();
  count_gap();
  if (first_timestamp_ < 0.0) first_timestamp_ = in_.timestamp_s;
  read_gripper(raw);
  if (status_.speed_scaling < 1.0 && result_.cycles % cycles_per_second_ == 1)
    log_("speed_scaling " + std::to_string(status_.speed_scaling) +
         ": the arm moves slower than commanded");

  const double dt = last_timestamp_ < 0.0 ? period_s_ : in_.timestamp_s - last_timestamp_;
  last_timestamp_ = in_.timestamp_s;
  const StopReason input_reason = safety_.check_input(in_, status_.safety_mode);
  if (input_reason != StopReason::kNone)
    begin_stop(input_reason, input_stop_text(input_reason, in_, status_.safety_mode, limits_),
               in_.timestamp_s);
  watch_program(raw);
  step_controller(dt);
  safety_.clamp(out_);
  timing_.computed = Clock::now();
  row_pending_ = true;
}

ControlCycle::RawStatus ControlCycle::read_package() {
  const OutputFields& f = link_.out_fields;
  in_.timestamp_s = f.timestamp.get(values_);
  in_.q_rad = vec6(f.q.get(values_));
  in_.qd_rad_per_s = vec6(f.qd.get(values_));
  in_.tcp_pose_base = vec6(f.tcp_pose.get(values_));
  in_.tcp_speed_base = vec6(f.tcp_speed.get(values_));
  in_.ft_raw_wrench = vec6(f.ft_raw_wrench.get(values_));
  in_.tool_accelerometer_m_per_s2 = vec3(f.tool_accelerometer.get(values_));
  f.status.read(values_, status_);
  status_.echoed_counter = f.echoed_counter.get(values_);
  RawStatus raw;
  raw.runtime_state = f.runtime_state.get(values_);
  raw.program_state = f.program_state.get(values_);
  raw.gripper_bits = f.gripper_status.get(values_);
  raw.gripper_width_m = f.gripper_width.get(values_);
  return raw;
}

// Missing packages: a timestamp gap is exact; it replaces the overdue count.
void ControlCycle::count_gap() {
  gap_ = last_timestamp_ < 0.0 ? 1 : std::lround((in_.timestamp_s - last_timestamp_) / period_s_);
  if (safety_.package_arrived(gap_) != StopReason::kNone)
    begin_stop(
        StopReason::kMissedDeadline,
        missing_text(
            ("skipped by the robot: timestamp gap of " + std::to_string(gap_) + " cycles").c_str()),
        in_.timestamp_s);
}

void ControlCycle::read_gripper(const RawStatus& raw) {
  if (link_.robotiq) {
    const gripper::GripperFeedback g = link_.robotiq->state();
    if (!g.connected)
      begin_stop(StopReason::kGripper,
                 "the Robotiq gripper's connection is lost: " + link_.robotiq->last_error(),
                 in_.timestamp_s);
    else if (g.fault != 0)
      begin_stop(StopReason::kGripper,
                 "the Robotiq gripper reports fault FLT " + std::to_string(g.fault),
                 in_.timestamp_s);
    else if (g.age_s > kGripperStateMaxAge_s)
      begin_stop(StopReason::kGripper,
                 "the Robotiq gripper's state is " + std::to_string(g.age_s) + " s old",
                 in_.timestamp_s);
    in_.gripper.moving = g.moving;
    in_.gripper.object_detected = g.object_detected;
    in_.gripper.width_m = g.width_m;
  } else if (params_.gripper.interface == GripperInterface::kToolDigitalOutput) {
    // No feedback: assume the fingers travel for assumed_travel_s after a command.
    const bool moving =
        gripper_command_time_s_ >= 0.0 &&
        in_.timestamp_s - gripper_command_time_s_ < params_.gripper.assumed_travel_s;
    in_.gripper.moving = moving;
    in_.gripper.object_detected = gripper_.sent().close && !moving;
    in_.gripper.width_m = gripper_.sent().close ? 0.0 : 0.14;
  } else {
    in_.gripper.moving = (raw.gripper_bits & 1) != 0;
    in_.gripper.object_detected = (raw.gripper_bits & 2) != 0;
    in_.gripper.width_m = raw.gripper_width_m;
  }
}

// The robot program: started (playing, and it reported a state), then still playing.
void ControlCycle::watch_program(const RawStatus& raw) {
  const bool playing = raw.runtime_state == rtde::code(rtde::RuntimeState::kPlaying);
  if (!program_seen_running_) {
    program_seen_running_ =
        playing && raw.program_state != static_cast<std::int32_t>(ProgramState::kNotRunning);
    if (!program_seen_running_ &&
        in_.timestamp_s - first_timestamp_ > params_.program_start_timeout_s)
      begin_stop(StopReason::kProgramStopped,
                 "the robot program did not start within runner.program_start_timeout_s = " +
                     std::to_string(params_.program_start_timeout_s) +
                     " s of the upload (Remote Control mode? an inactive gripper activating? "
                     "see the robot's log)",
                 in_.timestamp_s);
  } else if (!playing) {
    begin_stop(StopReason::kProgramStopped,
               "the robot program is no longer running (" +
                   rtde::describe_runtime_state(raw.runtime_state) + ")",
               in_.timestamp_s);
  }
  const bool stale_stop = raw.program_state == static_cast<std::int32_t>(ProgramState::kStopped) &&
                          result_.reason == StopReason::kNone && !options_.dry_run;
  if (stale_stop && !stale_reported_)
    log_("warning: the robot program stopped the arm on a stale command counter (commands " +
         std::to_string(params_.stale_cycles) + " cycles late); it resumes when they return");
  stale_reported_ = stale_stop;
}

void ControlCycle::step_controller(double dt) {
  // Until the robot program executes commands the controller is held at its first step, so
  // its virtual state does not run ahead of an arm that cannot follow yet.
  if (!program_seen_running_) controller_.reset();
  status_.program_running = program_seen_running_;
  const auto step = controller_.step(in_, dt, out_);
  result_.missed_periods = out_.diag.missed_periods;
  if (step == controller::StepStatus::kFault)
    begin_stop(StopReason::kControllerFault,
               "controller fault: " + controller::describe_faults(out_.diag.faults),
               in_.timestamp_s);
  if (step == controller::StepStatus::kDone)
    begin_stop(StopReason::kDone, "task done", in_.timestamp_s);
  if (in_.timestamp_s - first_timestamp_ > options_.max_duration_s)
    begin_stop(StopReason::kDone, "max_duration_s reached", in_.timestamp_s);
}

// ---------------------------------------------------------------------------------------------
// Command and record

// The command of this cycle: speedl while running, stopl once a stop reason is set (or in a
// dry run), with a new counter value.
void ControlCycle::fill_command(bool stopping) {
  const InputFields& f = link_.in_fields;
  const bool halt = stopping || options_.dry_run || !program_seen_running_;
  f.counter.set(cmd_, ++counter_);
  f.mode.set(cmd_, static_cast<std::int32_t>(halt ? RobotMode::kStop : RobotMode::kSpeedl));
  for (std::size_t i = 0; i < 6; ++i)
    f.twist[i].set(cmd_, halt ? 0.0 : out_.twist_base[static_cast<int>(i)]);
  f.accel.set(cmd_, stopping ? limits_.stop_decel_m_per_s2 : out_.accel_m_per_s2);
  if (!options_.dry_run && !stopping) command_gripper();
  // The registers carry what was sent: the robot program calls the gripper when they change.
  const controller::GripperCommand& g = gripper_.sent();
  f.gripper_close.set(cmd_, static_cast<std::int32_t>(g.close ? 1 : 0));
  f.grip_force.set(cmd_, g.force_N);
  f.finger_speed.set(cmd_, g.speed_m_per_s);
}

// A move, or a new grip force while closed (the close again), to the gripper that can take it.
void ControlCycle::command_gripper() {
  const GripperChange change = gripper_.update(out_.gripper);
  if (change == GripperChange::kMove) gripper_command_time_s_ = in_.timestamp_s;
  if ((change == GripperChange::kMove || change == GripperChange::kRegrip) && link_.robotiq) {
    const controller::GripperCommand& g = gripper_.sent();
    link_.robotiq->command(g.close, g.force_N, g.speed_m_per_s);
  }
  if (change == GripperChange::kRegripSkipped && gripper_.skipped_regrips() == 1)
    log_("the controller asks for a grip force of " + std::to_string(out_.gripper.force_N) +
         " N while closed; runner.gripper.interface tool_digital_output cannot set a force, so "
         "the gripper keeps its grip (said once)");
}

// False when nothing more can be sent: the loop ends.
bool ControlCycle::send_command() {
  try {
    link_.client.send(link_.inputs, cmd_);
    command_sent_ = true;
    timing_.sent = Clock::now();
    return true;
  } catch (const rtde::Error& e) {
    lost_connection(e);
  } catch (const std::exception& e) {
    // Nothing can carry a stop without a command package: leave it to the watchdog.
    begin_stop(StopReason::kInternalError,
               std::string("cannot send the command package (") + e.what() +
                   "); the robot program's watchdog stops the arm",
               last_timestamp_);
  }
  return false;
}

void ControlCycle::after_send(bool arrived) {
  if (arrived) {
    timing_.cycle = result_.cycles;
    timing_.timestamp_s = in_.timestamp_s;
    timing_.gap_cycles = gap_;
    timing_.counter_sent = counter_;
    timing_.echoed_counter = status_.echoed_counter;
  }
  if (row_pending_) {
    try {
      record_row();
    } catch (const std::exception& e) {
      loop_error(e);
    }
  }
  if (arrived && options_.on_cycle) {
    try {
      options_.on_cycle(timing_);
    } catch (const std::exception& e) {
      loop_error(e);
    }
  }
}

// The cycle's trace row, once its command went out.
void ControlCycle::record_row() {
  row_pending_ = false;
  trace::TraceRecorder* trace = link_.trace.get();
  // After a refused row the trace ends there: a later row would leave a hole in it.
  if (!trace || trace_refused_) return;
  trace::CycleStamp stamp;
  stamp.cycle = timing_.cycle;
  stamp.timestamp_s = timing_.timestamp_s;
  stamp.gap_cycles = timing_.gap_cycles;
  stamp.compute_s = std::chrono::duration<double>(timing_.computed - timing_.arrived).count();
  stamp.send_s = std::chrono::duration<double>(timing_.sent - timing_.arrived).count();
  stamp.counter_sent = timing_.counter_sent;
  stamp.echoed_counter = timing_.echoed_counter;
  trace_refused_ = !trace->failed() && !trace->push(in_, out_, status_, stamp);
  if (trace_refused_)
    begin_stop(StopReason::kTrace,
               "the trace writer fell behind: its ring of " + std::to_string(trace->capacity()) +
                   " rows is full (a slow disk?); stopping rather than dropping rows",
               in_.timestamp_s);
  if (trace->failed())
    begin_stop(StopReason::kTrace, "the trace cannot be written: " + trace->error(),
               in_.timestamp_s);
}

// ---------------------------------------------------------------------------------------------
// Shutdown

// True once the arm was seen still after the stop, or stop_timeout_s passed without.
bool ControlCycle::stop_settled(bool arrived) {
  const bool still = arrived && in_.tcp_speed_base.head<3>().norm() < limits_.still_speed_m_per_s;
  if (!still && Clock::now() - stop_began_ <= stop_timeout_) return false;
  result_.arm_still = still;
  if (!still)
    log_("the arm was not seen still within runner.safety.stop_timeout_s = " +
         std::to_string(limits_.stop_timeout_s) + " s");
  return true;
}

void ControlCycle::end_program() {
  link_.in_fields.counter.set(cmd_, ++counter_);
  link_.in_fields.mode.set(cmd_, static_cast<std::int32_t>(RobotMode::kExit));
  try {
    link_.client.send(link_.inputs, cmd_);
  } catch (const std::exception& e) {
    log_(std::string("while ending the robot program: ") + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Stop reasons

void ControlCycle::begin_stop(StopReason reason, const std::string& message, double t) {
  if (result_.reason != StopReason::kNone) return;
  result_.reason = reason;
  result_.message = message;
  result_.stop_cycle = result_.cycles;
  result_.stop_timestamp_s = t;
  stop_began_ = Clock::now();
  log_(std::string("stopping (") + stop_reason_name(reason) + "): " + message);
}

void ControlCycle::lost_connection(const std::exception& e) {
  const bool early =
      first_timestamp_ < 0.0 || last_timestamp_ - first_timestamp_ < kBootRestartWindow_s;
  begin_stop(StopReason::kDisconnected,
             std::string("connection to the robot lost (") + e.what() +
                 "); nothing more can be commanded: the robot program's watchdog (" +
                 std::to_string(params_.watchdog_hz) + " Hz) stops the arm" +
                 (early ? kBootRestartHint : ""),
             last_timestamp_);
}

void ControlCycle::loop_error(const std::exception& e) {
  begin_stop(StopReason::kInternalError,
             std::string("unexpected error in the control loop: ") + e.what(), last_timestamp_);
}

std::string ControlCycle::missing_text(const char* how) const {
  return std::to_string(safety_.missed_in_a_row()) + " packages missing in a row (" + how +
         "); runner.safety.max_missed_packages = " + std::to_string(limits_.max_missed_packages);
}

}  // namespace wabench::runner
