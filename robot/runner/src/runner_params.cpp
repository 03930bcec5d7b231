#include "robot/runner/runner_params.hpp"

#include <cmath>
#include <stdexcept>

#include "controller/number_text.hpp"

namespace wabench::runner {
namespace {

[[noreturn]] void reject(const std::string& field, const std::string& value, const char* expected) {
  throw std::invalid_argument("invalid runner parameter " + field + " = " + value + ": expected " +
                              expected);
}
void positive(const std::string& field, double v) {
  if (!std::isfinite(v) || v <= 0.0) reject(field, std::to_string(v), "a finite number > 0");
}
void port(const std::string& field, int v) {
  if (v < 1 || v > 65535) reject(field, std::to_string(v), "a TCP port 1-65535");
}

}  // namespace

void RunnerParams::validate() const {
  if (robot_host.empty()) reject("runner.robot_host", "\"\"", "an IP address or host name");
  port("runner.rtde_port", rtde_port);
  port("runner.script_port", script_port);
  if (frequency_hz && !(*frequency_hz > 0.0 && *frequency_hz <= 500.0))
    reject("runner.frequency_hz", std::to_string(*frequency_hz), "a rate in (0, 500] Hz");
  if (watchdog_hz < 1 || watchdog_hz > 500)
    reject("runner.watchdog_hz", std::to_string(watchdog_hz), "1-500 Hz");
  if (stale_cycles < 1) reject("runner.stale_cycles", std::to_string(stale_cycles), "at least 1");
  positive("runner.program_start_timeout_s", program_start_timeout_s);
  if (gripper.interface == GripperInterface::kRobotiqUrcap && gripper.urcap_preamble_file.empty())
    reject("runner.gripper.urcap_preamble_file", "\"\"",
           "the Robotiq URCap script preamble file when interface is robotiq_urcap");
  if (gripper.tool_output < 0 || gripper.tool_output > 1)
    reject("runner.gripper.tool_output", std::to_string(gripper.tool_output), "0 or 1");
  positive("runner.gripper.assumed_travel_s", gripper.assumed_travel_s);
  port("runner.gripper.socket_port", gripper.socket_port);
  const auto& s = safety;
  positive("runner.safety.max_speed_m_per_s", s.max_speed_m_per_s);
  positive("runner.safety.max_angular_speed_rad_per_s", s.max_angular_speed_rad_per_s);
  positive("runner.safety.max_accel_m_per_s2", s.max_accel_m_per_s2);
  positive("runner.safety.stop_decel_m_per_s2", s.stop_decel_m_per_s2);
  for (int i = 0; i < 3; ++i) {
    if (!(s.workspace_min_m[i] < s.workspace_max_m[i]))
      reject("runner.safety.workspace_min_m[" + std::to_string(i) + "]",
             std::to_string(s.workspace_min_m[i]), "below workspace_max_m on every axis");
  }
  positive("runner.safety.max_force_N", s.max_force_N);
  if (s.force_limit_samples < 1 || s.force_limit_samples > 500)
    reject("runner.safety.force_limit_samples", std::to_string(s.force_limit_samples), "1-500");
  if (s.max_missed_packages < 0)
    reject("runner.safety.max_missed_packages", std::to_string(s.max_missed_packages), ">= 0");
  positive("runner.safety.package_timeout_s", s.package_timeout_s);
  positive("runner.safety.still_speed_m_per_s", s.still_speed_m_per_s);
  positive("runner.safety.stop_timeout_s", s.stop_timeout_s);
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

RunnerParams runner_params_from_json(const nlohmann::json& j, const std::string& path) {
  RunnerParams params;
  config::JsonReader reader(j, path);
  visit(reader, params);
  reader.finish();
  try {
    params.validate();
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(e.what());
  }
  return params;
}

nlohmann::json to_json(const RunnerParams& params) {
  nlohmann::json j = nlohmann::json::object();
  config::JsonWriter writer(j);
  visit(writer, const_cast<RunnerParams&>(params));  // the writer only reads
  return j;
}

}  // namespace wabench::runner
