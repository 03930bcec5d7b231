#pragma once
/// The register protocol between ur5e_rtde_runner and its robot-side URScript program
/// (robot/urscript/wabench_speedl.script), and the virtual UR5e that executes the same protocol.
/// Registers 24 and up are the ones meant for external RTDE clients (0-23 may belong to
/// fieldbus adapters).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/rtde/field_binding.hpp"
#include "robot/rtde/recipe.hpp"

namespace wabench::runner {

/// Commands in input_int_register_25.
enum class RobotMode : std::int32_t {
  kStop = 0,    ///< stopl: decelerate and hold
  kSpeedl = 1,  ///< speedl(twist, accel, steptime) every cycle
  kExit = 2,    ///< stop and end the program
};

/// States the program reports in output_int_register_25.
enum class ProgramState : std::int32_t {
  kNotRunning = 0,
  kMoving = 1,   ///< executing speedl
  kStopped = 2,  ///< stopped: on request or a stale counter
  kEnded = 3,
};

/// Input registers (client -> robot).
inline constexpr int kCounterRegister = 24;       ///< input_int: sequence counter, +1 per cycle
inline constexpr int kModeRegister = 25;          ///< input_int: RobotMode
inline constexpr int kGripperCloseRegister = 26;  ///< input_int: 1 close, 0 open
inline constexpr int kTwistRegister0 = 24;        ///< input_double 24-29: vx vy vz wx wy wz
inline constexpr int kAccelRegister = 30;         ///< input_double: speedl acceleration
inline constexpr int kGripForceRegister = 31;     ///< input_double: grip force [N]
inline constexpr int kFingerSpeedRegister = 32;   ///< input_double: finger speed [m/s]
/// Output registers (robot -> client).
inline constexpr int kEchoRegister = 24;           ///< output_int: last counter seen
inline constexpr int kProgramStateRegister = 25;   ///< output_int: ProgramState
inline constexpr int kGripperStatusRegister = 26;  ///< output_int: bit 0 moving, bit 1 object
inline constexpr int kGripperWidthRegister = 24;   ///< output_double: finger opening [m]

/// The runner's output recipe, bound by name and type at setup: what the controller needs, the
/// robot's status, the echo and the gripper's state.
struct OutputFields {
  template <typename T>
  using F = rtde::BoundField<T>;
  F<double> timestamp;
  F<std::array<double, 6>> q;
  F<std::array<double, 6>> qd;
  F<std::array<double, 6>> tcp_pose;
  F<std::array<double, 6>> tcp_speed;
  F<std::array<double, 6>> ft_raw_wrench;
  F<std::array<double, 3>> tool_accelerometer;
  F<std::int32_t> robot_mode;
  F<std::int32_t> safety_mode;
  F<std::uint32_t> runtime_state;
  F<double> speed_scaling;
  F<std::int32_t> echoed_counter;
  F<std::int32_t> program_state;
  F<std::int32_t> gripper_status;
  F<double> gripper_width;
};

/// The runner's input recipe, bound the same way.
struct InputFields {
  template <typename T>
  using F = rtde::BoundField<T>;
  F<std::int32_t> counter;
  F<std::int32_t> mode;
  F<std::int32_t> gripper_close;
  std::array<F<double>, 6> twist;
  F<double> accel;
  F<double> grip_force;
  F<double> finger_speed;
};

/// Visits every output field with its RTDE name, in recipe order: v(name, field). The one list
/// the recipe names and the binding come from.
template <typename V>
void visit_fields(V& v, OutputFields& f) {
  const auto reg = [](const char* kind, int n) { return kind + std::to_string(n); };
  v("timestamp", f.timestamp);
  v("actual_q", f.q);
  v("actual_qd", f.qd);
  v("actual_TCP_pose", f.tcp_pose);
  v("actual_TCP_speed", f.tcp_speed);
  v("ft_raw_wrench", f.ft_raw_wrench);
  v("actual_tool_accelerometer", f.tool_accelerometer);
  v("robot_mode", f.robot_mode);
  v("safety_mode", f.safety_mode);
  v("runtime_state", f.runtime_state);
  v("speed_scaling", f.speed_scaling);
  v(reg("output_int_register_", kEchoRegister), f.echoed_counter);
  v(reg("output_int_register_", kProgramStateRegister), f.program_state);
  v(reg("output_int_register_", kGripperStatusRegister), f.gripper_status);
  v(reg("output_double_register_", kGripperWidthRegister), f.gripper_width);
}

template <typename V>
void visit_fields(V& v, InputFields& f) {
  const auto reg = [](const char* kind, int n) { return kind + std::to_string(n); };
  v(reg("input_int_register_", kCounterRegister), f.counter);
  v(reg("input_int_register_", kModeRegister), f.mode);
  v(reg("input_int_register_", kGripperCloseRegister), f.gripper_close);
  for (int i = 0; i < 6; ++i)
    v(reg("input_double_register_", kTwistRegister0 + i), f.twist[static_cast<std::size_t>(i)]);
  v(reg("input_double_register_", kAccelRegister), f.accel);
  v(reg("input_double_register_", kGripForceRegister), f.grip_force);
  v(reg("input_double_register_", kFingerSpeedRegister), f.finger_speed);
}

/// Names of the input recipe, in the order the runner fills them.
std::vector<std::string> input_recipe_names();

/// Names of the output recipe.
std::vector<std::string> output_recipe_names();

/// Binds every field in the recipes the controller answered; throws rtde::BindError naming
/// the first missing or mistyped one.
OutputFields bind_outputs(const rtde::Recipe& recipe);
InputFields bind_inputs(const rtde::Recipe& recipe);

}  // namespace wabench::runner
