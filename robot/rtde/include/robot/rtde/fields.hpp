#pragma once
// The RTDE field table: every field name a UR e-Series controller (software 5.x) knows, with its
// type, its unit and the first software version that has it where that matters. One table for
// the runner (which binds its recipe against it) and the virtual UR5e (which answers setup
// requests from it); names not in it are NOT_FOUND.
//
// Registers are named by pattern: <dir>_int_register_N and <dir>_double_register_N (N 0-47),
// <dir>_bit_registers0_to_31 / 32_to_63 (UINT32 words) and <dir>_bit_register_N (N 64-127), with
// dir "input" or "output"; input registers can be read back as outputs too.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "robot/rtde/field_type.hpp"

namespace wabench::rtde {

/// Registers per kind and direction (input_int_register_0 .. _47).
inline constexpr int kRegisterCount = 48;
/// Registers 0-23 are the ones a fieldbus adapter may claim; 24-47 belong to RTDE clients.
inline constexpr int kFieldbusRegisterCount = 24;

/// A controller software version, major.minor (bugfix and build do not add fields).
struct SoftwareVersion {
  std::uint32_t major = 0;
  std::uint32_t minor = 0;
};
constexpr bool operator<(SoftwareVersion a, SoftwareVersion b) {
  return a.major != b.major ? a.major < b.major : a.minor < b.minor;
}

/// One field of the table.
struct FieldSpec {
  std::string_view name;                ///< RTDE name (for registers: the name looked up)
  FieldType type = FieldType::kDouble;  ///< type string of the setup reply
  std::string_view unit;                ///< SI unit(s) of the value; empty for codes and bits
  SoftwareVersion since{};              ///< first version that has it (0.0: every 5.x)
};

enum class RegisterKind : std::uint8_t {
  kInt,      ///< <dir>_int_register_N, INT32
  kDouble,   ///< <dir>_double_register_N, DOUBLE
  kBitWord,  ///< <dir>_bit_registers0_to_31 (index 0) / 32_to_63 (index 1), UINT32
  kBit,      ///< <dir>_bit_register_N, N 64-127, BOOL
};

/// A register name taken apart.
struct RegisterName {
  bool input = true;  ///< input_* (client -> controller) or output_*
  RegisterKind kind = RegisterKind::kInt;
  int index = 0;  ///< register number (bit words: 0 or 1)
};

/// `name` as a register name, or nullopt (no leading zeros, numbers within range).
std::optional<RegisterName> parse_register_name(std::string_view name);

/// The field `name` can be read as an output, or nullopt (NOT_FOUND).
std::optional<FieldSpec> find_output_spec(std::string_view name);
/// The field `name` can be written as an input, or nullopt (NOT_FOUND).
std::optional<FieldSpec> find_input_spec(std::string_view name);

/// The fixed-name outputs and inputs, in the RTDE guide's order (registers not included).
const std::vector<FieldSpec>& fixed_output_specs();
const std::vector<FieldSpec>& fixed_input_specs();

/// True when a controller of `version` has the field.
constexpr bool available_in(const FieldSpec& field, SoftwareVersion version) {
  return !(version < field.since);
}

}  // namespace wabench::rtde
