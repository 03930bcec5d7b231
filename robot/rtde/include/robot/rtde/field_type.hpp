#pragma once
// RTDE field types: their exact type strings (as the controller writes them in setup replies),
// their wire sizes, and the Value variant that holds one field in memory.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace wabench::rtde {

/// Type of one RTDE field. The first ten are data types and are listed in the same order as the
/// alternatives of Value, so `Value::index() == static_cast<size_t>(type)`. kNotFound and kInUse
/// only appear in setup replies and make a recipe unusable.
enum class FieldType : std::uint8_t {
  kBool,           ///< "BOOL", 1 byte
  kUint8,          ///< "UINT8", 1 byte
  kUint32,         ///< "UINT32", 4 bytes
  kUint64,         ///< "UINT64", 8 bytes
  kInt32,          ///< "INT32", 4 bytes
  kDouble,         ///< "DOUBLE", 8 bytes
  kVector3d,       ///< "VECTOR3D", 3 doubles, 24 bytes
  kVector6d,       ///< "VECTOR6D", 6 doubles, 48 bytes
  kVector6Int32,   ///< "VECTOR6INT32", 24 bytes
  kVector6Uint32,  ///< "VECTOR6UINT32", 24 bytes
  kNotFound,       ///< "NOT_FOUND": the controller does not know the requested name
  kInUse,          ///< "IN_USE": the input is owned by another RTDE client or a fieldbus
};

/// Number of data types (kBool .. kVector6Uint32).
inline constexpr std::size_t kDataTypeCount = 10;

/// In-memory value of one field; alternative i corresponds to FieldType(i).
using Value = std::variant<bool, std::uint8_t, std::uint32_t, std::uint64_t, std::int32_t, double,
                           std::array<double, 3>, std::array<double, 6>,
                           std::array<std::int32_t, 6>, std::array<std::uint32_t, 6>>;

static_assert(std::variant_size_v<Value> == kDataTypeCount, "one Value alternative per data type");

/// Exact type string as used on the wire, e.g. "VECTOR6D" or "NOT_FOUND".
std::string_view type_name(FieldType type);

/// Bytes the type occupies in a data package; 0 for kNotFound and kInUse.
std::size_t wire_size(FieldType type);

/// True for the ten data types, false for kNotFound and kInUse.
constexpr bool is_data_type(FieldType type) {
  return static_cast<std::size_t>(type) < kDataTypeCount;
}

/// Type for an exact (case-sensitive) type string, or nullopt if the string is not one.
std::optional<FieldType> parse_field_type(std::string_view name);

/// Parses a comma-separated type list ("DOUBLE,VECTOR6D"); an empty string gives an empty list.
/// Throws ProtocolError naming the position and text of an unknown or empty entry.
std::vector<FieldType> parse_type_list(std::string_view list);

/// Splits a comma-separated name list; an empty string gives an empty list. Does not validate.
std::vector<std::string> split_list(std::string_view list);

/// Joins names with commas (the inverse of split_list).
std::string join_list(const std::vector<std::string>& names);

/// FieldType of the alternative a Value currently holds.
FieldType value_type(const Value& value);

/// Zero value of a data type (false, 0, or zero-filled array); throws std::invalid_argument for
/// kNotFound / kInUse.
Value default_value(FieldType type);

}  // namespace wabench::rtde
