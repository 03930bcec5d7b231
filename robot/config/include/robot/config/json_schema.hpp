#pragma once
/// The JSON Schema (draft 7) of a struct's field list, and a check of a document against one.
///
/// schema_of() walks the same visit() list that reads, writes and validates a struct
/// (json_fields.hpp), so the schema names exactly the keys the reader accepts, with each
/// number's rule as minimum / maximum, each enum's names and each vector's size. What a schema
/// cannot say - checks that relate two fields, a struct's validate() - stays with the reader.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "robot/config/json_fields.hpp"

namespace wabench::config {

/// Builds the schema of one JSON object through a struct's visit() function.
class SchemaWriter {
 public:
  explicit SchemaWriter(nlohmann::json& properties) : properties_(properties) {}

  template <typename T>
  void operator()(const char* key, const T& field, const fields::Rule& rule = fields::kFinite) {
    properties_[key] = schema(field, rule);
  }

  /// {"type": "object", "properties": ..., "additionalProperties": false} of a struct.
  template <typename T>
  static nlohmann::json object_schema(const T& value) {
    nlohmann::json properties = nlohmann::json::object();
    SchemaWriter sub(properties);
    visit(sub, const_cast<T&>(value));  // the writer only reads
    return {{"type", "object"}, {"properties", properties}, {"additionalProperties", false}};
  }

 private:
  static nlohmann::json number(const char* type, const fields::Rule& rule) {
    nlohmann::json s = {{"type", type}, {"description", rule.expected}};
    if (std::isfinite(rule.lo)) s[rule.lo_open ? "exclusiveMinimum" : "minimum"] = rule.lo;
    if (std::isfinite(rule.hi)) s[rule.hi_open ? "exclusiveMaximum" : "maximum"] = rule.hi;
    return s;
  }
  static nlohmann::json schema(double, const fields::Rule& rule) { return number("number", rule); }
  static nlohmann::json schema(int, const fields::Rule& rule) {
    nlohmann::json s = number("integer", rule);
    // The reader's 32-bit range, where the rule leaves it open.
    if (!s.contains("minimum") && !s.contains("exclusiveMinimum")) s["minimum"] = -2147483647;
    if (!s.contains("maximum") && !s.contains("exclusiveMaximum")) s["maximum"] = 2147483647;
    return s;
  }
  static nlohmann::json schema(std::uint64_t, const fields::Rule&) {
    return {{"type", "integer"}, {"minimum", 0}};
  }
  static nlohmann::json schema(bool, const fields::Rule&) { return {{"type", "boolean"}}; }
  static nlohmann::json schema(const std::string&, const fields::Rule&) {
    return {{"type", "string"}};
  }
  template <int N>
  static nlohmann::json schema(const Eigen::Matrix<double, N, 1>&, const fields::Rule& rule) {
    return {{"type", "array"}, {"items", number("number", rule)}, {"minItems", N}, {"maxItems", N}};
  }
  template <typename T>
  static nlohmann::json schema(const std::optional<T>&, const fields::Rule& rule) {
    return {{"anyOf", {schema(T{}, rule), {{"type", "null"}}}}};
  }
  template <typename T>
  static nlohmann::json schema(const std::vector<T>&, const fields::Rule& rule) {
    return {{"type", "array"}, {"items", schema(T{}, rule)}};
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static nlohmann::json schema(E, const fields::Rule&) {
    nlohmann::json names = nlohmann::json::array();
    for (const auto& entry : enum_table(E{})) names.push_back(entry.name);
    return {{"type", "string"}, {"enum", names}};
  }
  template <typename T, std::enable_if_t<std::is_class_v<T>, int> = 0>
  static auto schema(const T& v, const fields::Rule&)
      -> decltype(visit(std::declval<SchemaWriter&>(), const_cast<T&>(v)), nlohmann::json()) {
    return object_schema(v);
  }

  nlohmann::json& properties_;
};

/// The schema of a struct's JSON form (an object that refuses keys it does not list).
template <typename T>
nlohmann::json schema_of(const T& value) {
  return SchemaWriter::object_schema(value);
}

/// Checks `document` against the JSON Schema `schema` (draft 7, strong types: 1.0 is no
/// integer); throws ConfigError naming `where`, the path of the first violation (e.g.
/// scene.payload.mass_kg or an unknown key scene.bogus) and what the schema expected.
void check_against_schema(const nlohmann::json& document, const nlohmann::json& schema,
                          const std::string& where);

}  // namespace wabench::config
