#include "robot/rtde/field_type.hpp"

#include <stdexcept>

#include "robot/rtde/error.hpp"

namespace wabench::rtde {
namespace {

struct TypeInfo {
  FieldType type;
  std::string_view name;
  std::size_t size;
};

// Indexed by the enum value; kept in enum order (checked by the static_assert below).
constexpr std::array<TypeInfo, 12> kTypes{{
    {FieldType::kBool, "BOOL", 1},
    {FieldType::kUint8, "UINT8", 1},
    {FieldType::kUint32, "UINT32", 4},
    {FieldType::kUint64, "UINT64", 8},
    {FieldType::kInt32, "INT32", 4},
    {FieldType::kDouble, "DOUBLE", 8},
    {FieldType::kVector3d, "VECTOR3D", 24},
    {FieldType::kVector6d, "VECTOR6D", 48},
    {FieldType::kVector6Int32, "VECTOR6INT32", 24},
    {FieldType::kVector6Uint32, "VECTOR6UINT32", 24},
    {FieldType::kNotFound, "NOT_FOUND", 0},
    {FieldType::kInUse, "IN_USE", 0},
}};

constexpr bool table_in_enum_order() {
  for (std::size_t i = 0; i < kTypes.size(); ++i) {
    if (static_cast<std::size_t>(kTypes[i].type) != i) {
      return false;
    }
  }
  return true;
}
static_assert(table_in_enum_order(), "kTypes must be indexed by FieldType");

const TypeInfo& info(FieldType type) {
  const auto i = static_cast<std::size_t>(type);
  if (i >= kTypes.size()) {
    throw std::invalid_argument("FieldType value " + std::to_string(i) + " is not a field type");
  }
  return kTypes[i];
}

}  // namespace

std::string_view type_name(FieldType type) {
  return info(type).name;
}

std::size_t wire_size(FieldType type) {
  return info(type).size;
}

std::optional<FieldType> parse_field_type(std::string_view name) {
  for (const TypeInfo& t : kTypes) {
    if (t.name == name) {
      return t.type;
    }
  }
  return std::nullopt;
}

std::vector<FieldType> parse_type_list(std::string_view list) {
  std::vector<FieldType> out;
  if (list.empty()) {
    return out;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string_view item = list.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const std::optional<FieldType> type = parse_field_type(item);
    if (!type) {
      throw ProtocolError("unknown field type \"" + std::string(item) + "\" at position " +
                          std::to_string(out.size()) + " of type list \"" + std::string(list) +
                          "\"");
    }
    out.push_back(*type);
    if (comma == std::string_view::npos) {
      break;
    }
    start = comma + 1;
  }
  return out;
}

std::vector<std::string> split_list(std::string_view list) {
  std::vector<std::string> out;
  if (list.empty()) {
    return out;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    if (comma == std::string_view::npos) {
      out.emplace_back(list.substr(start));
      break;
    }
    out.emplace_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

std::string join_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i != 0) {
      out += ',';
    }
    out += names[i];
  }
  return out;
}

FieldType value_type(const Value& value) {
  return static_cast<FieldType>(value.index());
}

Value default_value(FieldType type) {
  switch (type) {
    case FieldType::kBool:
      return false;
    case FieldType::kUint8:
      return std::uint8_t{0};
    case FieldType::kUint32:
      return std::uint32_t{0};
    case FieldType::kUint64:
      return std::uint64_t{0};
    case FieldType::kInt32:
      return std::int32_t{0};
    case FieldType::kDouble:
      return 0.0;
    case FieldType::kVector3d:
      return std::array<double, 3>{};
    case FieldType::kVector6d:
      return std::array<double, 6>{};
    case FieldType::kVector6Int32:
      return std::array<std::int32_t, 6>{};
    case FieldType::kVector6Uint32:
      return std::array<std::uint32_t, 6>{};
    case FieldType::kNotFound:
    case FieldType::kInUse:
      break;
  }
  throw std::invalid_argument("default_value: " + std::string(type_name(type)) +
                              " is not a data type");
}

}  // namespace wabench::rtde
