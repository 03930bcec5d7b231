#pragma once
/// The runner's real-time stage: one control cycle per received RTDE package (read, safety, the
/// controller step, the command, the trace row), and once a stop reason is set the stop itself
/// (stopl every iteration until the arm is still or stop_timeout_s passed, then the program's
/// end). Private to the runner library; Ur5eRunner::run() drives it after open_robot_link().
///
/// Allocation: everything the cycle touches is sized at construction (the value vectors, the
/// client's buffers, the trace ring). Strings are built only when a stop is decided and for the
/// rare log line (a speed_scaling below 1 every 500 cycles, a stale-counter warning, the first
/// grip force a tool digital output cannot set).
///
/// Errors: nothing the loop catches leaves run_once(); a caught exception is a stop reason
/// (StopReason::kInternalError), a broken connection ends the loop (StopReason::kDisconnected).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "robot/rtde/field_type.hpp"
#include "robot/runner/gripper_requests.hpp"
#include "robot/runner/runner.hpp"
#include "robot/runner/safety.hpp"
#include "robot/trace/trace_recorder.hpp"
#include "robot_link.hpp"

namespace wabench::runner {

/// What the cycle reads of the runner itself; every member outlives the cycle.
struct RunnerContext {
  const RunnerParams& params;
  const RunnerOptions& options;
  const LogSink& log;
  const std::atomic<bool>& stop_requested;  ///< Ur5eRunner::request_stop()
  double period_s;                          ///< controller.safety.nominal_period_s
};

/// The parts Ur5eRunner::run() made for the cycle; every member outlives the cycle.
struct CycleParts {
  controller::CycleController& controller;  ///< the task's, or the tool identification
  SafetySupervisor& safety;
  RobotLink& link;  ///< opened by open_robot_link()
  RunResult& result;
};

class ControlCycle {
 public:
  /// Prepares the command (stopl) and value buffers; the first package is due within a second.
  ControlCycle(const RunnerContext& context, CycleParts parts);

  /// One iteration: the next package or its deadline, the cycle on it, the command out, the
  /// trace row; when stopping, the program's end once the arm is still. False: the run is over.
  bool run_once();

  /// Timestamp of the last package received [s] (-1 before the first).
  double last_timestamp_s() const { return last_timestamp_; }

 private:
  using Clock = std::chrono::steady_clock;

  // Read, safety, controller.
  bool on_receive(bool arrived);
  void process_package();
  struct RawStatus;
  RawStatus read_package();
  void count_gap();
  void read_gripper(const RawStatus& report);
  void watch_program(const RawStatus& report);
  void step_controller(double dt);
  // Command and record.
  void fill_command(bool stopping);
  void command_gripper();
  bool send_command();
  void after_send(bool arrived);
  void record_row();
  // Shutdown: stop, wait still, end the program.
  bool stop_settled(bool arrived);
  void end_program();
  // Stop reasons: the first one set is the run's.
  void begin_stop(StopReason reason, const std::string& message, double t);
  void lost_connection(const std::exception& e);
  void loop_error(const std::exception& e);
  std::string missing_text(const char* how) const;

  const RunnerParams& params_;
  const RunnerOptions& options_;
  const LogSink& log_;
  const std::atomic<bool>& stop_requested_;
  const SafetyLimits& limits_;
  const double period_s_;
  controller::CycleController& controller_;
  SafetySupervisor& safety_;
  RobotLink& link_;
  RunResult& result_;

  std::vector<rtde::Value> cmd_;
  std::vector<rtde::Value> values_;
  controller::ControllerInput in_;
  controller::ControllerOutput out_;
  trace::RobotStatus status_;
  CycleTiming timing_;
  std::int32_t counter_ = 0;
  double first_timestamp_ = -1.0;
  double last_timestamp_ = -1.0;
  double gripper_command_time_s_ = -1.0;  // the last move (close or open)
  GripperRequests gripper_{can_set_grip_force(params_.gripper.interface)};
  bool program_seen_running_ = false;
  bool stale_reported_ = false;
  bool command_sent_ = false;
  bool row_pending_ = false;  // process_package() ran; its trace row waits for the send
  bool trace_refused_ = false;
  long gap_ = 1;  // timestamp gap of the last package [periods]
  const Clock::duration period_;
  const long cycles_per_second_;  // rare log lines repeat at most once a second
  const Clock::duration overdue_after_;
  const Clock::duration stop_timeout_;
  Clock::time_point deadline_;
  Clock::time_point stop_began_;
};

}  // namespace wabench::runner
