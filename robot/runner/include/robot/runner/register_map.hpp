#pragma once
/// The register protocol between ur5e_rtde_runner and its robot-side URScript program
/// (robot/urscript/wabench_speedl.script), and the virtual UR5e that executes the same protocol.
/// Registers 24 and up are the ones meant for external RTDE clients (0-23 may belong to
/// fieldbus adapters).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "robot/rtde/field_binding.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/trace/trace_schema.hpp"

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

/// The robot-status fields the robot streams under their own RTDE names (trace::RobotStatus's
/// field list, StatusSource::kRtdeOutput), each bound by its name with its type in the RTDE
/// field table. Construction lists them (allocates); read() copies their values into a
/// RobotStatus and does not allocate.
class StatusFields {
 public:
  StatusFields();
  /// v(name, field) for each, in the list's order, with its BoundField<T>.
  template <typename V>
  void visit(V& v) {
    for (Entry& e : entries_) std::visit([&](auto& field) { v(e.name, field); }, e.field);
  }
  /// The bound fields' values of one output package into status.
  void read(const std::vector<rtde::Value>& values, trace::RobotStatus& status) const {
    for (const Entry& e : entries_) e.store(e.field, values, status);
  }

 private:
  using Field = std::variant<rtde::BoundField<double>, rtde::BoundField<std::int32_t>,
                             rtde::BoundField<std::uint32_t>>;
  struct Entry {
    std::string name;
    Field field;
    std::function<void(const Field&, const std::vector<rtde::Value>&, trace::RobotStatus&)> store;
  };
  struct Lister;
  std::vector<Entry> entries_;
};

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
  StatusFields status;
  F<std::uint32_t> runtime_state;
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
  f.status.visit(v);
  v("runtime_state", f.runtime_state);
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
