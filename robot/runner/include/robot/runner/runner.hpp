#pragma once
/// ur5e_rtde_runner's core: one controller cycle per received RTDE data package at the
/// controller's one control period (controller.safety.nominal_period_s; the RTDE output rate is
/// its inverse), the register protocol to the robot program, per-cycle safety, and the trace
/// recorded off the real-time thread.
///
/// Sequence: construct (validates) -> run(), in three stages (src/robot_link.hpp,
/// src/control_cycle.hpp):
/// - setup: trace file, connection, controller version, NOT_FOUND / IN_USE fields, the recipes
///   bound by name and type, the gripper, START, then the program upload. The robot program is
///   uploaded only once START was accepted, and no input package is sent before the first output
///   package arrived.
/// - the cycle, once per package: read, safety, controller step, command, trace row. While
///   packages are overdue the runner resends its last command (same counter), so the watchdog
///   sees the runner alive and the missed-package stop stays the runner's. A cycle's trace row
///   goes to the recorder once its command was sent (so the row carries the send time); a full
///   trace ring stops the run from the next cycle on.
/// - shutdown: every stop reason, an exception inside the loop included, makes the runner
///   command stopl in the same cycle (the register write leaves with that cycle's input
///   package), keep commanding it, wait for the arm to be still (or stop_timeout_s), end the
///   program, disconnect and flush the trace.
///
/// Errors: setup throws SetupFailure before anything is commanded (the message names the cause).
/// Once streaming, failures are stop reasons in RunResult, not exceptions. A broken connection
/// cannot carry a stop: the robot program's watchdog stops the arm.
///
/// Threading: run() on one thread (optionally SCHED_FIFO, RunnerOptions::realtime_priority);
/// on_cycle and the log are called from it. request_stop() from any thread or a signal handler.
/// The trace is written by the recorder's own thread.
///
/// Allocation: setup allocates; the cycle does not in steady state (buffers sized at setup, the
/// trace ring preallocated). Strings are made only when a stop is decided and for rare log lines.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "controller/controller.hpp"
#include "robot/runner/runner_params.hpp"
#include "robot/runner/safety.hpp"

namespace wabench::runner {

/// Timing of one control cycle (steady_clock), for benchmarks.
struct CycleTiming {
  using TimePoint = std::chrono::steady_clock::time_point;
  long cycle = 0;                   ///< packages received so far, this one included
  double timestamp_s = 0.0;         ///< robot timestamp of the package
  long gap_cycles = 1;              ///< timestamp gap to the previous package (1: none skipped)
  TimePoint arrived;                ///< receive returned the package
  TimePoint computed;               ///< controller step and safety checks done
  TimePoint sent;                   ///< the command package was written to the socket
  std::int32_t counter_sent = 0;    ///< sequence counter of that command
  std::int32_t echoed_counter = 0;  ///< counter the robot program echoed in this package
};

/// Setup failed: nothing was commanded (the message names the cause).
class SetupFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunnerOptions {
  bool dry_run = false;    ///< read and compute, command zero (stopl) and leave the gripper
  std::string trace_path;  ///< trace.csv to write as it goes; empty = none
  /// timings.csv beside the trace (one row per trace row: trace::CycleStamp); empty = none
  std::string timings_path;
  /// Trace rows the ring between the loop and the trace writer holds (16 s at 500 Hz); a full
  /// ring stops the run (StopReason::kTrace), it never drops a row.
  std::size_t trace_buffer_rows = 8192;
  double max_duration_s = 300.0;  ///< stop after this much robot time from the first package
  /// SCHED_FIFO priority (1-99) for the thread calling run(); 0 keeps its scheduling. If the
  /// system refuses, a warning is logged and the run goes on.
  int realtime_priority = 0;
  /// The robot program to send, as render_robot_program() made it (the run folder keeps these
  /// bytes); empty: rendered from the runner params when the link opens.
  std::string program;
  /// Called once per received package after its command went out (from run()'s thread); must
  /// be quick. Empty: none.
  std::function<void(const CycleTiming&)> on_cycle;
};

struct RunResult {
  StopReason reason = StopReason::kNone;
  std::string message;   ///< human-readable cause
  long cycles = 0;       ///< control cycles run
  long stop_cycle = -1;  ///< cycle in which the stop was first commanded
  /// Robot time at which the stop was decided: the timestamp of the package that showed the
  /// reason, or for missing packages the timestamp the last of them would have carried [s].
  double stop_timestamp_s = -1.0;
  double robot_time_s = 0.0;  ///< timestamp of the last package received [s]
  bool arm_still = false;     ///< the arm was seen below still_speed after the stop
  long missed_periods = 0;   ///< control periods missed (timestamp gaps), as the controller counted
  long resent_commands = 0;  ///< commands resent while packages were overdue (watchdog refresh)
  std::size_t trace_high_water = 0;  ///< most trace rows waiting for the writer at once
  std::string controller_version;    ///< "5.15.0 build 0", as the robot reported it
};

class Ur5eRunner {
 public:
  /// Validates both parameter sets (std::invalid_argument naming the field).
  Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
             RunnerOptions options);

  /// Runs the task; see the file comment. Throws SetupFailure before anything was commanded.
  RunResult run();
  /// The same with `controller` in the task controller's place (the tool identification,
  /// controller/tool_identification.hpp), built from the same controller parameters.
  RunResult run(controller::CycleController& controller);

  /// Asks the loop to stop (async-signal-safe: sets an atomic flag).
  void request_stop() { stop_requested_.store(true); }

  /// Receives every log line (setup, stop reasons, robot text messages); default stderr.
  void set_log(std::function<void(const std::string&)> log) { log_ = std::move(log); }

 private:
  controller::ControllerParams controller_params_;
  RunnerParams params_;
  RunnerOptions options_;
  double output_rate_hz_ = 0.0;
  std::atomic<bool> stop_requested_{false};
  std::function<void(const std::string&)> log_;
};

}  // namespace wabench::runner
