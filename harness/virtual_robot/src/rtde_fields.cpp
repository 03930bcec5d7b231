#include "harness/virtual_robot/rtde_fields.hpp"

#include <string>
#include <utility>

namespace wabench::harness {
namespace {

using rtde::FieldType;

struct NamedOutput {
  std::string_view name;
  OutputSource source;
  FieldType type;
};

struct NamedInput {
  std::string_view name;
  FieldType type;
};

// Fixed-name outputs of the RTDE guide (e-Series, software 5.x) with their type strings.
constexpr NamedOutput kOutputs[] = {
    {"timestamp", OutputSource::kTimestamp, FieldType::kDouble},
    {"target_q", OutputSource::kTargetQ, FieldType::kVector6d},
    {"target_qd", OutputSource::kTargetQd, FieldType::kVector6d},
    {"target_qdd", OutputSource::kZero, FieldType::kVector6d},
    {"target_current", OutputSource::kZero, FieldType::kVector6d},
    {"target_moment", OutputSource::kZero, FieldType::kVector6d},
    {"actual_q", OutputSource::kActualQ, FieldType::kVector6d},
    {"actual_qd", OutputSource::kActualQd, FieldType::kVector6d},
    {"actual_current", OutputSource::kZero, FieldType::kVector6d},
    {"joint_control_output", OutputSource::kZero, FieldType::kVector6d},
    {"actual_TCP_pose", OutputSource::kActualTcpPose, FieldType::kVector6d},
    {"actual_TCP_speed", OutputSource::kActualTcpSpeed, FieldType::kVector6d},
    {"actual_TCP_force", OutputSource::kActualTcpForce, FieldType::kVector6d},
    {"target_TCP_pose", OutputSource::kTargetTcpPose, FieldType::kVector6d},
    {"target_TCP_speed", OutputSource::kTargetTcpSpeed, FieldType::kVector6d},
    {"actual_digital_input_bits", OutputSource::kZero, FieldType::kUint64},
    {"joint_temperatures", OutputSource::kZero, FieldType::kVector6d},
    {"actual_execution_time", OutputSource::kActualExecutionTime, FieldType::kDouble},
    {"robot_mode", OutputSource::kRobotMode, FieldType::kInt32},
    {"joint_mode", OutputSource::kJointMode, FieldType::kVector6Int32},
    {"safety_mode", OutputSource::kSafetyMode, FieldType::kInt32},
    {"safety_status", OutputSource::kSafetyStatus, FieldType::kInt32},
    {"actual_tool_accelerometer", OutputSource::kToolAccelerometer, FieldType::kVector3d},
    {"speed_scaling", OutputSource::kSpeedScaling, FieldType::kDouble},
    {"target_speed_fraction", OutputSource::kTargetSpeedFraction, FieldType::kDouble},
    {"actual_momentum", OutputSource::kZero, FieldType::kDouble},
    {"actual_main_voltage", OutputSource::kZero, FieldType::kDouble},
    {"actual_robot_voltage", OutputSource::kZero, FieldType::kDouble},
    {"actual_robot_current", OutputSource::kZero, FieldType::kDouble},
    {"actual_joint_voltage", OutputSource::kZero, FieldType::kVector6d},
    {"actual_digital_output_bits", OutputSource::kZero, FieldType::kUint64},
    {"runtime_state", OutputSource::kRuntimeState, FieldType::kUint32},
    {"elbow_position", OutputSource::kZero, FieldType::kVector3d},
    {"elbow_velocity", OutputSource::kZero, FieldType::kVector3d},
    {"robot_status_bits", OutputSource::kRobotStatusBits, FieldType::kUint32},
    {"safety_status_bits", OutputSource::kSafetyStatusBits, FieldType::kUint32},
    {"analog_io_types", OutputSource::kZero, FieldType::kUint32},
    {"standard_analog_input0", OutputSource::kZero, FieldType::kDouble},
    {"standard_analog_input1", OutputSource::kZero, FieldType::kDouble},
    {"standard_analog_output0", OutputSource::kZero, FieldType::kDouble},
    {"standard_analog_output1", OutputSource::kZero, FieldType::kDouble},
    {"io_current", OutputSource::kZero, FieldType::kDouble},
    {"euromap67_input_bits", OutputSource::kZero, FieldType::kUint32},
    {"euromap67_output_bits", OutputSource::kZero, FieldType::kUint32},
    {"euromap67_24V_voltage", OutputSource::kZero, FieldType::kDouble},
    {"euromap67_24V_current", OutputSource::kZero, FieldType::kDouble},
    {"tool_mode", OutputSource::kZero, FieldType::kUint32},
    {"tool_analog_input_types", OutputSource::kZero, FieldType::kUint32},
    {"tool_analog_input0", OutputSource::kZero, FieldType::kDouble},
    {"tool_analog_input1", OutputSource::kZero, FieldType::kDouble},
    {"tool_output_voltage", OutputSource::kZero, FieldType::kInt32},
    {"tool_output_current", OutputSource::kZero, FieldType::kDouble},
    {"tool_temperature", OutputSource::kZero, FieldType::kDouble},
    {"tcp_force_scalar", OutputSource::kZero, FieldType::kDouble},
    {"tool_output_mode", OutputSource::kZero, FieldType::kUint8},
    {"tool_digital_output0_mode", OutputSource::kZero, FieldType::kUint8},
    {"tool_digital_output1_mode", OutputSource::kZero, FieldType::kUint8},
    {"payload", OutputSource::kZero, FieldType::kDouble},
    {"payload_cog", OutputSource::kZero, FieldType::kVector3d},
    {"payload_inertia", OutputSource::kZero, FieldType::kVector6d},
    {"script_control_line", OutputSource::kZero, FieldType::kUint32},
    {"ft_raw_wrench", OutputSource::kFtRawWrench, FieldType::kVector6d},
    {"joint_position_deviation_ratio", OutputSource::kZero, FieldType::kDouble},
    {"collision_detection_ratio", OutputSource::kZero, FieldType::kDouble},
    {"time_scale_source", OutputSource::kZero, FieldType::kInt32},
};

// Fixed-name inputs that have no effect on the virtual robot.
constexpr NamedInput kIgnoredInputs[] = {
    {"speed_slider_mask", FieldType::kUint32},
    {"speed_slider_fraction", FieldType::kDouble},
    {"standard_digital_output_mask", FieldType::kUint8},
    {"standard_digital_output", FieldType::kUint8},
    {"configurable_digital_output_mask", FieldType::kUint8},
    {"configurable_digital_output", FieldType::kUint8},
    {"tool_digital_output_mask", FieldType::kUint8},
    {"tool_digital_output", FieldType::kUint8},
    {"standard_analog_output_mask", FieldType::kUint8},
    {"standard_analog_output_type", FieldType::kUint8},
    {"standard_analog_output_0", FieldType::kDouble},
    {"standard_analog_output_1", FieldType::kDouble},
    {"external_force_torque", FieldType::kVector6d},
};

// Parses the decimal number that follows `prefix` in `name` ("output_int_register_" + "24");
// nullopt unless the rest is 1-3 digits within [lo, hi] without a leading zero.
std::optional<int> suffix_number(std::string_view name, std::string_view prefix, int lo, int hi) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) {
    return std::nullopt;
  }
  const std::string_view digits = name.substr(prefix.size());
  if (digits.size() > 3 || (digits.size() > 1 && digits[0] == '0')) {
    return std::nullopt;
  }
  int value = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') {
      return std::nullopt;
    }
    value = value * 10 + (c - '0');
  }
  if (value < lo || value > hi) {
    return std::nullopt;
  }
  return value;
}

// Register-style names shared by both directions: "<dir>_int_register_N" etc.
template <typename Make>
auto find_register(std::string_view name, std::string_view dir, Make make)
    -> decltype(make(0, 0, FieldType::kBool)) {
  const std::string d(dir);
  if (const auto n = suffix_number(name, d + "_int_register_", 0, kRegisterCount - 1)) {
    return make(0, *n, FieldType::kInt32);
  }
  if (const auto n = suffix_number(name, d + "_double_register_", 0, kRegisterCount - 1)) {
    return make(1, *n, FieldType::kDouble);
  }
  if (name == d + "_bit_registers0_to_31") {
    return make(2, 0, FieldType::kUint32);
  }
  if (name == d + "_bit_registers32_to_63") {
    return make(2, 1, FieldType::kUint32);
  }
  if (const auto n = suffix_number(name, d + "_bit_register_", 64, 127)) {
    return make(3, *n, FieldType::kBool);
  }
  return std::nullopt;
}

}  // namespace

std::optional<OutputField> find_output_field(std::string_view name) {
  for (const NamedOutput& o : kOutputs) {
    if (o.name == name) {
      return OutputField{o.source, 0, o.type};
    }
  }
  constexpr OutputSource kOutputKinds[] = {
      OutputSource::kOutputIntRegister, OutputSource::kOutputDoubleRegister,
      OutputSource::kOutputBitWord, OutputSource::kOutputBitRegister};
  constexpr OutputSource kInputKinds[] = {
      OutputSource::kInputIntRegister, OutputSource::kInputDoubleRegister,
      OutputSource::kInputBitWord, OutputSource::kInputBitRegister};
  if (auto f = find_register(name, "output", [&](int kind, int index, FieldType type) {
        return std::optional<OutputField>(OutputField{kOutputKinds[kind], index, type});
      })) {
    return f;
  }
  return find_register(name, "input", [&](int kind, int index, FieldType type) {
    return std::optional<OutputField>(OutputField{kInputKinds[kind], index, type});
  });
}

std::optional<InputField> find_input_field(std::string_view name) {
  for (const NamedInput& i : kIgnoredInputs) {
    if (i.name == name) {
      return InputField{InputTarget::kIgnored, 0, i.type};
    }
  }
  constexpr InputTarget kKinds[] = {InputTarget::kIntRegister, InputTarget::kDoubleRegister,
                                    InputTarget::kBitWord, InputTarget::kBitRegister};
  return find_register(name, "input", [&](int kind, int index, FieldType type) {
    return std::optional<InputField>(InputField{kKinds[kind], index, type});
  });
}

bool is_fieldbus_input(const InputField& field) {
  switch (field.target) {
    case InputTarget::kIntRegister:
    case InputTarget::kDoubleRegister:
      return field.index < kFieldbusRegisterCount;
    case InputTarget::kBitWord:
      return true;
    case InputTarget::kBitRegister:
    case InputTarget::kIgnored:
      return false;
  }
  return false;
}

bool apply_input(const InputField& field, const rtde::Value& value, InputRegisters& registers) {
  if (rtde::value_type(value) != field.type) {
    return false;
  }
  const auto i = static_cast<std::size_t>(field.index);
  switch (field.target) {
    case InputTarget::kIgnored:
      break;
    case InputTarget::kIntRegister:
      registers.values.int_registers[i] = std::get<std::int32_t>(value);
      ++registers.int_updates[i];
      break;
    case InputTarget::kDoubleRegister:
      registers.values.double_registers[i] = std::get<double>(value);
      ++registers.double_updates[i];
      break;
    case InputTarget::kBitWord: {
      const std::uint32_t word = std::get<std::uint32_t>(value);
      for (std::size_t b = 0; b < 32; ++b) {
        registers.values.bits[32 * i + b] = ((word >> b) & 1U) != 0;
      }
      break;
    }
    case InputTarget::kBitRegister:
      registers.values.bits[i] = std::get<bool>(value);
      break;
  }
  return true;
}

std::uint32_t pack_bit_word(const std::array<bool, 128>& bits, int word) {
  std::uint32_t out = 0;
  const auto base = static_cast<std::size_t>(32 * word);
  for (std::size_t b = 0; b < 32; ++b) {
    if (bits[base + b]) {
      out |= 1U << b;
    }
  }
  return out;
}

}  // namespace wabench::harness
