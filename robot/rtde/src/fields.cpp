#include "robot/rtde/fields.hpp"

#include <string>

namespace wabench::rtde {
namespace {

using T = FieldType;

// Fixed-name outputs (e-Series, software 5.x), with their type strings and units.
const std::vector<FieldSpec> kOutputs = {
    {"timestamp", T::kDouble, "s"},
    {"target_q", T::kVector6d, "rad"},
    {"target_qd", T::kVector6d, "rad/s"},
    {"target_qdd", T::kVector6d, "rad/s^2"},
    {"target_current", T::kVector6d, "A"},
    {"target_moment", T::kVector6d, "N m"},
    {"actual_q", T::kVector6d, "rad"},
    {"actual_qd", T::kVector6d, "rad/s"},
    {"actual_current", T::kVector6d, "A"},
    {"joint_control_output", T::kVector6d, "A"},
    {"actual_TCP_pose", T::kVector6d, "m, rad (rotation vector)"},
    {"actual_TCP_speed", T::kVector6d, "m/s, rad/s"},
    {"actual_TCP_force", T::kVector6d, "N, N m"},
    {"target_TCP_pose", T::kVector6d, "m, rad (rotation vector)"},
    {"target_TCP_speed", T::kVector6d, "m/s, rad/s"},
    {"actual_digital_input_bits", T::kUint64, ""},
    {"joint_temperatures", T::kVector6d, "degC"},
    {"actual_execution_time", T::kDouble, "ms"},
    {"robot_mode", T::kInt32, ""},
    {"joint_mode", T::kVector6Int32, ""},
    {"safety_mode", T::kInt32, ""},
    {"safety_status", T::kInt32, ""},
    {"actual_tool_accelerometer", T::kVector3d, "m/s^2"},
    {"speed_scaling", T::kDouble, ""},
    {"target_speed_fraction", T::kDouble, ""},
    {"actual_momentum", T::kDouble, "kg m/s"},
    {"actual_main_voltage", T::kDouble, "V"},
    {"actual_robot_voltage", T::kDouble, "V"},
    {"actual_robot_current", T::kDouble, "A"},
    {"actual_joint_voltage", T::kVector6d, "V"},
    {"actual_digital_output_bits", T::kUint64, ""},
    {"runtime_state", T::kUint32, ""},
    {"elbow_position", T::kVector3d, "m"},
    {"elbow_velocity", T::kVector3d, "m/s"},
    {"robot_status_bits", T::kUint32, ""},
    {"safety_status_bits", T::kUint32, ""},
    {"analog_io_types", T::kUint32, ""},
    {"standard_analog_input0", T::kDouble, "A or V"},
    {"standard_analog_input1", T::kDouble, "A or V"},
    {"standard_analog_output0", T::kDouble, "A or V"},
    {"standard_analog_output1", T::kDouble, "A or V"},
    {"io_current", T::kDouble, "mA"},
    {"euromap67_input_bits", T::kUint32, ""},
    {"euromap67_output_bits", T::kUint32, ""},
    {"euromap67_24V_voltage", T::kDouble, "V"},
    {"euromap67_24V_current", T::kDouble, "mA"},
    {"tool_mode", T::kUint32, ""},
    {"tool_analog_input_types", T::kUint32, ""},
    {"tool_analog_input0", T::kDouble, "A or V"},
    {"tool_analog_input1", T::kDouble, "A or V"},
    {"tool_output_voltage", T::kInt32, "V"},
    {"tool_output_current", T::kDouble, "mA"},
    {"tool_temperature", T::kDouble, "degC"},
    {"tcp_force_scalar", T::kDouble, "N"},
    {"tool_output_mode", T::kUint8, ""},
    {"tool_digital_output0_mode", T::kUint8, ""},
    {"tool_digital_output1_mode", T::kUint8, ""},
    {"payload", T::kDouble, "kg"},
    {"payload_cog", T::kVector3d, "m"},
    {"payload_inertia", T::kVector6d, "kg m^2"},
    {"script_control_line", T::kUint32, ""},
    // The raw (not payload-compensated) wrench of the e-Series' built-in sensor: 5.9 and later.
    {"ft_raw_wrench", T::kVector6d, "N, N m", {5, 9}},
    {"joint_position_deviation_ratio", T::kDouble, ""},
    {"collision_detection_ratio", T::kDouble, ""},
    {"time_scale_source", T::kInt32, ""},
};

// Fixed-name inputs.
const std::vector<FieldSpec> kInputs = {
    {"speed_slider_mask", T::kUint32, ""},
    {"speed_slider_fraction", T::kDouble, ""},
    {"standard_digital_output_mask", T::kUint8, ""},
    {"standard_digital_output", T::kUint8, ""},
    {"configurable_digital_output_mask", T::kUint8, ""},
    {"configurable_digital_output", T::kUint8, ""},
    {"tool_digital_output_mask", T::kUint8, ""},
    {"tool_digital_output", T::kUint8, ""},
    {"standard_analog_output_mask", T::kUint8, ""},
    {"standard_analog_output_type", T::kUint8, ""},
    {"standard_analog_output_0", T::kDouble, ""},
    {"standard_analog_output_1", T::kDouble, ""},
    {"external_force_torque", T::kVector6d, "N, N m"},
};

// The decimal number after `prefix` in `name`: 1-3 digits within [lo, hi], no leading zero.
std::optional<int> suffix_number(std::string_view name, std::string_view prefix, int lo, int hi) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return std::nullopt;
  const std::string_view digits = name.substr(prefix.size());
  if (digits.size() > 3 || (digits.size() > 1 && digits[0] == '0')) return std::nullopt;
  int value = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  if (value < lo || value > hi) return std::nullopt;
  return value;
}

std::optional<RegisterName> parse_in(std::string_view name, bool input) {
  const std::string d = input ? "input" : "output";
  if (const auto n = suffix_number(name, d + "_int_register_", 0, kRegisterCount - 1))
    return RegisterName{input, RegisterKind::kInt, *n};
  if (const auto n = suffix_number(name, d + "_double_register_", 0, kRegisterCount - 1))
    return RegisterName{input, RegisterKind::kDouble, *n};
  if (name == d + "_bit_registers0_to_31") return RegisterName{input, RegisterKind::kBitWord, 0};
  if (name == d + "_bit_registers32_to_63") return RegisterName{input, RegisterKind::kBitWord, 1};
  if (const auto n = suffix_number(name, d + "_bit_register_", 64, 127))
    return RegisterName{input, RegisterKind::kBit, *n};
  return std::nullopt;
}

FieldSpec register_spec(std::string_view name, const RegisterName& r) {
  constexpr FieldType kTypes[] = {T::kInt32, T::kDouble, T::kUint32, T::kBool};
  return FieldSpec{name, kTypes[static_cast<int>(r.kind)], ""};
}

std::optional<FieldSpec> find_fixed(const std::vector<FieldSpec>& table, std::string_view name) {
  for (const FieldSpec& f : table)
    if (f.name == name) return f;
  return std::nullopt;
}

}  // namespace

std::optional<RegisterName> parse_register_name(std::string_view name) {
  if (auto r = parse_in(name, true)) return r;
  return parse_in(name, false);
}

std::optional<FieldSpec> find_output_spec(std::string_view name) {
  if (auto f = find_fixed(kOutputs, name)) return f;
  if (const auto r = parse_register_name(name)) return register_spec(name, *r);
  return std::nullopt;
}

std::optional<FieldSpec> find_input_spec(std::string_view name) {
  if (auto f = find_fixed(kInputs, name)) return f;
  if (const auto r = parse_register_name(name); r && r->input) return register_spec(name, *r);
  return std::nullopt;
}

const std::vector<FieldSpec>& fixed_output_specs() {
  return kOutputs;
}
const std::vector<FieldSpec>& fixed_input_specs() {
  return kInputs;
}

}  // namespace wabench::rtde
