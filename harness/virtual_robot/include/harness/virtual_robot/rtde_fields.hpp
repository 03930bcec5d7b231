#pragma once
/// Where the virtual UR5e's RTDE fields come from or go to. Names and types are robot/rtde's
/// field table (robot/rtde/fields.hpp); names not in it are NOT_FOUND. Known fields the virtual
/// robot does not model (currents, voltages, analog I/O, ...) are streamed as zero.
///
/// Also the register file that RTDE clients and the robot-side program share: 48 int and 48
/// double registers per direction plus 128 bit registers, with per-register update counts for
/// the watchdog (which sees updates, not changed values).

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "robot/rtde/field_type.hpp"
#include "robot/rtde/fields.hpp"

namespace wabench::harness {

using rtde::kFieldbusRegisterCount;
using rtde::kRegisterCount;

/// Where an output field's value comes from.
enum class OutputSource : std::uint8_t {
  kZero,  ///< known to UR, not modelled: zero of its type
  kTimestamp,
  kActualQ,
  kActualQd,
  kTargetQ,
  kTargetQd,
  kActualTcpPose,
  kTargetTcpPose,
  kActualTcpSpeed,
  kTargetTcpSpeed,
  kActualTcpForce,
  kFtRawWrench,
  kToolAccelerometer,
  kRobotMode,
  kJointMode,
  kSafetyMode,
  kSafetyStatus,
  kRuntimeState,
  kRobotStatusBits,
  kSafetyStatusBits,
  kSpeedScaling,
  kTargetSpeedFraction,
  kActualExecutionTime,
  kOutputIntRegister,     ///< index = register
  kOutputDoubleRegister,  ///< index = register
  kOutputBitWord,         ///< index 0: bits 0-31, 1: bits 32-63
  kOutputBitRegister,     ///< index = bit 64-127
  kInputIntRegister,      ///< inputs can be read back as outputs
  kInputDoubleRegister,
  kInputBitWord,
  kInputBitRegister,
};

/// One output field: its type and source.
struct OutputField {
  OutputSource source = OutputSource::kZero;        ///< where the value comes from
  int index = 0;                                    ///< register or bit number, if any
  rtde::FieldType type = rtde::FieldType::kDouble;  ///< type string of the setup reply
};

/// Where an input field's value goes.
enum class InputTarget : std::uint8_t {
  kIgnored,         ///< known to UR (speed slider, digital outputs, ...), no effect here
  kIntRegister,     ///< index = register
  kDoubleRegister,  ///< index = register
  kBitWord,         ///< index 0: bits 0-31, 1: bits 32-63
  kBitRegister,     ///< index = bit 64-127
};

/// One input field: its type and target.
struct InputField {
  InputTarget target = InputTarget::kIgnored;       ///< where the value goes
  int index = 0;                                    ///< register or bit number, if any
  rtde::FieldType type = rtde::FieldType::kDouble;  ///< type string of the setup reply
};

/// Output field called `name` on a controller of `version`, or nullopt (NOT_FOUND: unknown, or
/// newer than that version).
std::optional<OutputField> find_output_field(std::string_view name,
                                             rtde::SoftwareVersion version = {5, 15});

/// Input field called `name`, or nullopt (NOT_FOUND).
std::optional<InputField> find_input_field(std::string_view name);

/// True for the inputs a fieldbus adapter claims: int/double registers 0-23 and bit registers
/// 0-63 (the two bit words).
bool is_fieldbus_input(const InputField& field);

/// The registers of one direction.
struct RegisterBank {
  std::array<std::int32_t, kRegisterCount> int_registers{};  ///< *_int_register_N
  std::array<double, kRegisterCount> double_registers{};     ///< *_double_register_N
  std::array<bool, 128> bits{};                              ///< *_bit_register(s) 0-127
};

/// The input registers plus how often each was written (the watchdog counts updates).
struct InputRegisters {
  RegisterBank values;                                         ///< last value written
  std::array<std::uint32_t, kRegisterCount> int_updates{};     ///< writes per int register
  std::array<std::uint32_t, kRegisterCount> double_updates{};  ///< writes per double register
};

/// Writes `value` (of field.type) into `registers` and counts the update. Returns false if the
/// value's type does not match (nothing written).
bool apply_input(const InputField& field, const rtde::Value& value, InputRegisters& registers);

/// Bits [32 * word, 32 * word + 32) of `bits` packed into a uint32, bit 0 first.
std::uint32_t pack_bit_word(const std::array<bool, 128>& bits, int word);

}  // namespace wabench::harness
