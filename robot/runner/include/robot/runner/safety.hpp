#pragma once
/// Per-cycle safety of the runner: command clamps, workspace box, force limit, robot safety
/// state, missed package deadlines. Pure logic (no I/O), so it is tested alone.

#include <cstdint>
#include <string>

#include "controller/controller.hpp"
#include "robot/runner/runner_params.hpp"

namespace wabench::runner {

enum class StopReason {
  kNone = 0,
  kSafetyMode,       ///< safety_mode other than normal (e.g. protective stop)
  kMissedDeadline,   ///< too many packages missed in a row
  kControllerFault,  ///< the controller raised a fault
  kWorkspace,        ///< TCP outside the workspace box
  kForceLimit,       ///< measured force above the limit
  kSignal,           ///< SIGINT / SIGTERM
  kDone,             ///< the task finished
  kDisconnected,     ///< the connection to the robot broke
  kProgramStopped,   ///< the robot program stopped or paused (watchdog, stale counter, ...)
  kInternalError,    ///< an exception or unexpected state inside the control loop
  kTrace,            ///< the trace could not keep up (ring full) or failed to write
  kGripper,          ///< the gripper reported a fault or its connection broke
};

const char* stop_reason_name(StopReason reason);

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetyLimits& limits) : limits_(limits) {}

  /// Checks one cycle's input and the robot's safety_mode (normal); a reason to stop, or
  /// kNone. Call once per package: the force limit counts consecutive samples.
  StopReason check_input(const controller::ControllerInput& in, int safety_mode);

  /// The missed-package policy (SafetyLimits::max_missed_packages, package_timeout_s): a
  /// package is missing when its cycle's timestamp never arrives (the robot skipped it: a gap
  /// in the timestamps) or when it is overdue (no package package_timeout_s after the last
  /// one, then one more per period). More than max_missed_packages missing in a row is a stop.
  ///
  /// A package arrived `gap_cycles` cycles after the previous one (1 = none skipped): the
  /// count becomes gap_cycles - 1, replacing overdue counts with the exact one.
  StopReason package_arrived(long gap_cycles);
  /// One more package is overdue.
  StopReason package_overdue();

  /// Clamps a command to the speed and acceleration limits (in place).
  void clamp(controller::ControllerOutput& out) const;

  const SafetyLimits& limits() const { return limits_; }
  int missed_in_a_row() const { return missed_in_a_row_; }

 private:
  SafetyLimits limits_;
  int missed_in_a_row_ = 0;
  int force_over_in_a_row_ = 0;
};

}  // namespace wabench::runner
