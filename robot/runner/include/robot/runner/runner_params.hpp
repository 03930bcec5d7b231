#pragma once
/// Parameters of ur5e_rtde_runner: where the robot is, the robot-side program, the safety
/// limits checked every cycle, and the trace. Read from the "runner" section of the same JSON
/// config `wabench run` reads (its "controller" section configures the controller).

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "controller/params.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::runner {

/// How the robot program drives the gripper.
enum class GripperInterface {
  kRobotiqUrcap,       ///< the Robotiq URCap's script functions (preamble file required)
  kToolDigitalOutput,  ///< a tool digital output (closed = high); no width or object feedback
  kRobotiqSocket,      ///< the Robotiq URCap's ASCII server (socket_port), driven by the runner
};

struct GripperScriptParams {
  GripperInterface interface = GripperInterface::kToolDigitalOutput;
  std::string urcap_preamble_file;  ///< Robotiq URCap script preamble to include (robotiq_urcap)
  int tool_output = 0;              ///< tool digital output index (tool_digital_output)
  double assumed_travel_s = 1.0;    ///< without feedback: time after which a grasp counts as done
  std::string socket_host;          ///< Robotiq URCap server (robotiq_socket); empty = robot_host
  int socket_port = 63352;          ///< Robotiq URCap server port (robotiq_socket)
};

struct SafetyLimits {
  double max_speed_m_per_s = 0.5;  ///< TCP speed command clamp
  double max_angular_speed_rad_per_s = 0.5;
  double max_accel_m_per_s2 = 4.0;                    ///< speedl acceleration clamp
  double stop_decel_m_per_s2 = 2.0;                   ///< stopl deceleration
  Eigen::Vector3d workspace_min_m{-0.7, 0.1, -0.05};  ///< TCP box, base frame; outside: stop
  Eigen::Vector3d workspace_max_m{0.4, 0.85, 0.45};
  double max_force_N = 45.0;  ///< |ft_raw force| above this ...
  /// ... in this many consecutive samples: stop. 3 (6 ms): a contact transient of one or two
  /// samples (a pad hitting the block) passes, a sustained push does not.
  int force_limit_samples = 3;
  /// Missing packages tolerated in a row (skipped by the robot or overdue); one more is a stop.
  /// The last command holds meanwhile: at most (max_missed_packages + 1) cycles of it.
  int max_missed_packages = 2;
  /// The next package is overdue this long after the previous one arrived; then one more per
  /// period [s]. 1.5 periods: a 1 ms late package is tolerated, and a stop decided on overdue
  /// packages falls between two robot cycles, so it acts in the next one.
  double package_timeout_s = 0.003;
  double still_speed_m_per_s = 0.001;  ///< the arm counts as stopped below this
  double stop_timeout_s = 2.0;         ///< give up waiting for the arm to be still
};

struct RunnerParams {
  std::string robot_host = "192.168.1.10";  ///< the robot's IP address
  int rtde_port = 30004;
  int script_port = 30002;  ///< secondary interface (Remote Control mode)
  /// RTDE output rate [Hz]: 1 / controller.safety.nominal_period_s, the one control period. A
  /// config may repeat it; a value that differs is an error (check_control_period).
  std::optional<double> frequency_hz;
  int watchdog_hz = 250;  ///< rtde_set_watchdog minimum update rate
  int stale_cycles = 3;   ///< counter unchanged this many cycles: stopl
  /// The robot program must report running this long after the upload [s]; robotiq_urcap
  /// activates an inactive gripper first, which takes a few seconds.
  double program_start_timeout_s = 2.0;
  GripperScriptParams gripper;
  SafetyLimits safety;
  std::string script_file;  ///< robot program template; empty = the shipped one

  /// Each field's rule, then the checks relating fields; std::invalid_argument naming the field.
  void validate() const;
};

/// The UR5e's servo cycle [s]: RTDE streams one package per cycle at 500 Hz, or every k-th.
inline constexpr double kRobotCycle_s = controller::kControlPeriod_s;

/// Checks that the runner can run the controller's period: a whole number of robot cycles (so
/// robot timestamps fall on it) and, if runner.frequency_hz is given, its inverse. Throws
/// config::ConfigError naming both keys. Returns the RTDE output rate [Hz].
double check_control_period(const RunnerParams& runner, const controller::ControllerParams& c);

/// The runner section from JSON (strict; ConfigError names the path).
RunnerParams runner_params_from_json(const nlohmann::json& j);
nlohmann::json to_json(const RunnerParams& params);

/// Field lists with their rules (controller/field_rules.hpp) and enum names, found by ADL.
inline constexpr fields::Rule kPort = fields::range(1, 65535, "a TCP port 1-65535");
template <typename V>
void visit(V& v, GripperScriptParams& p) {
  v("interface", p.interface);
  v("urcap_preamble_file", p.urcap_preamble_file);
  v("tool_output", p.tool_output, fields::range(0, 1, "0 or 1"));
  v("assumed_travel_s", p.assumed_travel_s, fields::kPositive);
  v("socket_host", p.socket_host);
  v("socket_port", p.socket_port, kPort);
}
template <typename V>
void visit(V& v, SafetyLimits& p) {
  v("max_speed_m_per_s", p.max_speed_m_per_s, fields::kPositive);
  v("max_angular_speed_rad_per_s", p.max_angular_speed_rad_per_s, fields::kPositive);
  v("max_accel_m_per_s2", p.max_accel_m_per_s2, fields::kPositive);
  v("stop_decel_m_per_s2", p.stop_decel_m_per_s2, fields::kPositive);
  v("workspace_min_m", p.workspace_min_m);
  v("workspace_max_m", p.workspace_max_m);  // above workspace_min_m: validate()
  v("max_force_N", p.max_force_N, fields::kPositive);
  v("force_limit_samples", p.force_limit_samples, fields::range(1, 500, "1-500"));
  v("max_missed_packages", p.max_missed_packages, fields::kNonNegative);
  v("package_timeout_s", p.package_timeout_s, fields::kPositive);
  v("still_speed_m_per_s", p.still_speed_m_per_s, fields::kPositive);
  v("stop_timeout_s", p.stop_timeout_s, fields::kPositive);
}
template <typename V>
void visit(V& v, RunnerParams& p) {
  v("robot_host", p.robot_host);
  v("rtde_port", p.rtde_port, kPort);
  v("script_port", p.script_port, kPort);
  v("frequency_hz", p.frequency_hz, fields::above_up_to(0.0, 500.0, "a rate in (0, 500] Hz"));
  v("watchdog_hz", p.watchdog_hz, fields::range(1, 500, "1-500 Hz"));
  v("stale_cycles", p.stale_cycles, fields::at_least(1, "at least 1"));
  v("program_start_timeout_s", p.program_start_timeout_s, fields::kPositive);
  v("gripper", p.gripper);
  v("safety", p.safety);
  v("script_file", p.script_file);
}
inline const std::array<fields::EnumName<GripperInterface>, 3>& enum_table(GripperInterface) {
  static const std::array<fields::EnumName<GripperInterface>, 3> t{
      {{GripperInterface::kRobotiqUrcap, "robotiq_urcap"},
       {GripperInterface::kToolDigitalOutput, "tool_digital_output"},
       {GripperInterface::kRobotiqSocket, "robotiq_socket"}}};
  return t;
}

}  // namespace wabench::runner
