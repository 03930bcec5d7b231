#include "harness/virtual_robot/rtde_fields.hpp"

#include <cstddef>

#include "robot/rtde/fields.hpp"

namespace wabench::harness {
namespace {

using rtde::FieldType;

struct NamedSource {
  std::string_view name;
  OutputSource source;
};

// The outputs the virtual UR5e models; every other name of rtde's field table streams zero.
constexpr NamedSource kModelled[] = {
    {"timestamp", OutputSource::kTimestamp},
    {"target_q", OutputSource::kTargetQ},
    {"target_qd", OutputSource::kTargetQd},
    {"actual_q", OutputSource::kActualQ},
    {"actual_qd", OutputSource::kActualQd},
    {"actual_TCP_pose", OutputSource::kActualTcpPose},
    {"actual_TCP_speed", OutputSource::kActualTcpSpeed},
    {"actual_TCP_force", OutputSource::kActualTcpForce},
    {"target_TCP_pose", OutputSource::kTargetTcpPose},
    {"target_TCP_speed", OutputSource::kTargetTcpSpeed},
    {"actual_execution_time", OutputSource::kActualExecutionTime},
    {"robot_mode", OutputSource::kRobotMode},
    {"joint_mode", OutputSource::kJointMode},
    {"safety_mode", OutputSource::kSafetyMode},
    {"safety_status", OutputSource::kSafetyStatus},
    {"actual_tool_accelerometer", OutputSource::kToolAccelerometer},
    {"speed_scaling", OutputSource::kSpeedScaling},
    {"target_speed_fraction", OutputSource::kTargetSpeedFraction},
    {"runtime_state", OutputSource::kRuntimeState},
    {"robot_status_bits", OutputSource::kRobotStatusBits},
    {"safety_status_bits", OutputSource::kSafetyStatusBits},
    {"ft_raw_wrench", OutputSource::kFtRawWrench},
};

}  // namespace

std::optional<OutputField> find_output_field(std::string_view name, rtde::SoftwareVersion version) {
  const auto spec = rtde::find_output_spec(name);
  if (!spec || !rtde::available_in(*spec, version)) return std::nullopt;
  if (const auto r = rtde::parse_register_name(name)) {
    constexpr OutputSource kOutputKinds[] = {
        OutputSource::kOutputIntRegister, OutputSource::kOutputDoubleRegister,
        OutputSource::kOutputBitWord, OutputSource::kOutputBitRegister};
    constexpr OutputSource kInputKinds[] = {
        OutputSource::kInputIntRegister, OutputSource::kInputDoubleRegister,
        OutputSource::kInputBitWord, OutputSource::kInputBitRegister};
    const auto kind = static_cast<std::size_t>(r->kind);
    return OutputField{r->input ? kInputKinds[kind] : kOutputKinds[kind], r->index, spec->type};
  }
  for (const NamedSource& m : kModelled)
    if (m.name == name) return OutputField{m.source, 0, spec->type};
  return OutputField{OutputSource::kZero, 0, spec->type};
}

std::optional<InputField> find_input_field(std::string_view name) {
  const auto spec = rtde::find_input_spec(name);
  if (!spec) return std::nullopt;
  const auto r = rtde::parse_register_name(name);
  if (!r) return InputField{InputTarget::kIgnored, 0, spec->type};
  constexpr InputTarget kKinds[] = {InputTarget::kIntRegister, InputTarget::kDoubleRegister,
                                    InputTarget::kBitWord, InputTarget::kBitRegister};
  return InputField{kKinds[static_cast<std::size_t>(r->kind)], r->index, spec->type};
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
