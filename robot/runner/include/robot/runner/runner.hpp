#pragma once
/// ur5e_rtde_runner's core: one controller cycle per received RTDE data package, the register
/// protocol to the robot program, per-cycle safety, and the trace written as it goes.
///
/// Setup failures (connection, NOT_FOUND / IN_USE fields, refused START) throw before anything
/// is commanded. Once streaming, every stop reason makes the runner command stopl in the same
/// cycle, wait for the arm to be still (or stop_timeout_s), end the program and return.

#include <atomic>
#include <functional>
#include <string>

#include "controller/controller.hpp"
#include "robot/runner/runner_params.hpp"
#include "robot/runner/safety.hpp"

namespace wabench::runner {

struct RunnerOptions {
  bool dry_run = false;           ///< read and compute, command zero (stopl) and leave the gripper
  std::string trace_path;         ///< trace.csv to write as it goes; empty = none
  double max_duration_s = 300.0;  ///< stop after this much robot time
};

struct RunResult {
  StopReason reason = StopReason::kNone;
  std::string message;   ///< human-readable cause
  long cycles = 0;       ///< control cycles run
  long stop_cycle = -1;  ///< cycle in which the stop was first commanded
  double robot_time_s = 0.0;
  bool arm_still = false;  ///< the arm was seen below still_speed after the stop
};

class Ur5eRunner {
 public:
  Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
             RunnerOptions options);

  /// Runs the task; see the file comment. Throws on setup failures.
  RunResult run();

  /// Asks the loop to stop (async-signal-safe: sets an atomic flag).
  void request_stop() { stop_requested_.store(true); }

  /// Receives every log line (setup, stop reasons, robot text messages); default stderr.
  void set_log(std::function<void(const std::string&)> log) { log_ = std::move(log); }

 private:
  controller::ControllerParams controller_params_;
  RunnerParams params_;
  RunnerOptions options_;
  std::atomic<bool> stop_requested_{false};
  std::function<void(const std::string&)> log_;
};

}  // namespace wabench::runner
