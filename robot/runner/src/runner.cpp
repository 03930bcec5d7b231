#include "robot/runner/runner.hpp"

#include <cstdio>
#include <string>

#include "control_cycle.hpp"
#include "robot_link.hpp"

namespace wabench::runner {

Ur5eRunner::Ur5eRunner(const controller::ControllerParams& controller, const RunnerParams& runner,
                       RunnerOptions options)
    : controller_params_(controller), params_(runner), options_(std::move(options)) {
  controller_params_.validate();
  params_.validate();
  output_rate_hz_ = check_control_period(params_, controller_params_);
  log_ = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

// The three stages: setup (throws SetupFailure), the cycle until the run is over (the stop
// included), shutdown.
RunResult Ur5eRunner::run() {
  controller::WrenchAwareController controller(controller_params_);
  return run(controller);
}

RunResult Ur5eRunner::run(controller::CycleController& controller) {
  RunResult result;
  SafetySupervisor safety(params_.safety);
  RobotLink link;
  open_robot_link(link, params_, options_, output_rate_hz_, log_, result);

  const RunnerContext context{params_, options_, log_, stop_requested_,
                              controller_params_.safety.nominal_period_s};
  ControlCycle cycle(context, CycleParts{controller, safety, link, result});
  while (cycle.run_once()) {
  }
  result.robot_time_s = cycle.last_timestamp_s();

  close_robot_link(link, result, log_);
  if (result.missed_periods > 0)
    log_(std::to_string(result.missed_periods) + " control periods missed (timestamp gaps)");
  return result;
}

}  // namespace wabench::runner
