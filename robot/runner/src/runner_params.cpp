#include "robot/runner/runner_params.hpp"

#include <cmath>
#include <stdexcept>

#include "controller/number_text.hpp"

namespace wabench::runner {
void RunnerParams::validate() const {
  fields::validate_fields(*this, "runner");
  // Checks beyond one number's range.
  if (robot_host.empty()) fields::reject("runner.robot_host", "\"\"", "an IP address or host name");
  if (gripper.interface == GripperInterface::kRobotiqUrcap && gripper.urcap_preamble_file.empty())
    fields::reject("runner.gripper.urcap_preamble_file", "\"\"",
                   "the Robotiq URCap script preamble file when interface is robotiq_urcap");
  for (int i = 0; i < 3; ++i) {
    if (!(safety.workspace_min_m[i] < safety.workspace_max_m[i]))
      fields::reject("runner.safety.workspace_min_m[" + std::to_string(i) + "]",
                     safety.workspace_min_m[i],
                     "below runner.safety.workspace_max_m[" + std::to_string(i) +
                         "] = " + controller::number_text(safety.workspace_max_m[i]));
  }
}

double check_control_period(const RunnerParams& runner, const controller::ControllerParams& c) {
  const double period = c.safety.nominal_period_s;
  const double cycles = period / kRobotCycle_s;
  const std::string p = controller::number_text(period);
  if (!(cycles >= 1.0 - 1e-9) || std::abs(cycles - std::round(cycles)) > 1e-9)
    throw config::ConfigError("invalid value at controller.safety.nominal_period_s: got " + p +
                              ", expected a whole number of the UR5e's 0.002 s cycles (0.002, "
                              "0.004, ...), so that robot timestamps fall on the control period");
  const double rate_hz = 1.0 / period;
  if (runner.frequency_hz && std::abs(*runner.frequency_hz * period - 1.0) > 1e-9) {
    throw config::ConfigError(
        "runner.frequency_hz = " + controller::number_text(*runner.frequency_hz) +
        " contradicts controller.safety.nominal_period_s = " + p +
        " s: the RTDE output rate is the controller's rate (" + controller::number_text(rate_hz) +
        " Hz); leave runner.frequency_hz out");
  }
  // The watchdog must outlast a normal gap between commands, or it stops a healthy run.
  if (1.0 / runner.watchdog_hz < 2.0 * period - 1e-12)
    throw config::ConfigError("runner.watchdog_hz = " + std::to_string(runner.watchdog_hz) +
                              " expects a command every " +
                              std::to_string(1e3 / runner.watchdog_hz) +
                              " ms; controller.safety.nominal_period_s = " + p +
                              " s needs at most " + std::to_string(0.5 / period) + " Hz");
  return rate_hz;
}

RunnerParams runner_params_from_json(const nlohmann::json& j) {
  return config::read_section<RunnerParams>(j, "runner");
}

nlohmann::json to_json(const RunnerParams& params) {
  return config::write_section(params);
}

}  // namespace wabench::runner
