#pragma once
/// Strict JSON <-> struct mapping shared by every config of the project.
///
/// A struct lists its fields once, with their rules, in a visit(visitor, struct) function
/// (controller/field_rules.hpp); the same list reads, writes and validates it, so reading what
/// was written gives the struct back. Reading is strict: a key the struct does not have, a value
/// of the wrong type or size, or a non-finite number is a ConfigError naming the full path (e.g.
/// "controller.admittance.mass_kg[1]") and what was expected. Keys left out keep the struct's
/// defaults. read_section() is the one way a config section is read: fields, then validate().

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "controller/field_rules.hpp"

namespace wabench::config {

/// A bad config value; the message names the path, the value and what was expected.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A trial config's top-level sections, one list for wabench and the UR5e runner (its table and
/// who reads each: trial_config_sections.cpp); any other key is a ConfigError naming it.
void check_trial_config_sections(const nlohmann::json& config, const std::string& where);
/// The trial config's JSON Schema as committed (robot/config/trial_config.schema.json, written by
/// `wabench schema`): every key of every section with its type and range.
const char* trial_config_schema_text();
/// Checks a whole trial config against that schema: the runner's check of the sections it does
/// not read itself (scene, sensor, trial, twin), so a config it runs is one wabench reads. Throws
/// ConfigError naming `where` and the key. Checks that relate two fields stay with wabench.
void check_trial_config_schema(const nlohmann::json& config, const std::string& where);

/// Names of an enum's values in JSON (enum_table() beside each enum's field list).
template <typename E>
using EnumName = fields::EnumName<E>;

/// Reads one JSON object into a struct through its visit() function.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& object, std::string path);

  template <typename T>
  void operator()(const char* key, T& field, const fields::Rule& = fields::kFinite) {
    const auto it = find(key);
    if (it != nullptr) read(*it, field, child(key));
  }

  /// Call after visiting: any key not visited is an error.
  void finish() const;

  const std::string& path() const { return path_; }

 private:
  const nlohmann::json* find(const char* key);
  std::string child(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] static void fail(const std::string& path, const nlohmann::json& value,
                                const std::string& expected);

  static void read(const nlohmann::json& j, double& v, const std::string& path);
  static void read(const nlohmann::json& j, int& v, const std::string& path);
  static void read(const nlohmann::json& j, std::uint64_t& v, const std::string& path);
  static void read(const nlohmann::json& j, bool& v, const std::string& path);
  static void read(const nlohmann::json& j, std::string& v, const std::string& path);
  template <int N>
  static void read(const nlohmann::json& j, Eigen::Matrix<double, N, 1>& v,
                   const std::string& path) {
    if (!j.is_array() || j.size() != static_cast<std::size_t>(N))
      fail(path, j, "an array of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i)
      read(j[static_cast<std::size_t>(i)], v[i], path + "[" + std::to_string(i) + "]");
  }
  template <typename T>
  static void read(const nlohmann::json& j, std::optional<T>& v, const std::string& path) {
    if (j.is_null()) {
      v.reset();
      return;
    }
    T value{};
    read(j, value, path);
    v = value;
  }
  template <typename T>
  static void read(const nlohmann::json& j, std::vector<T>& v, const std::string& path) {
    if (!j.is_array()) fail(path, j, "an array");
    v.clear();
    for (std::size_t i = 0; i < j.size(); ++i) {
      T item{};
      read(j[i], item, path + "[" + std::to_string(i) + "]");
      v.push_back(std::move(item));
    }
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static void read(const nlohmann::json& j, E& v, const std::string& path) {
    std::string names;
    if (j.is_string()) {
      for (const auto& entry : enum_table(E{})) {
        if (j.get<std::string>() == entry.name) {
          v = entry.value;
          return;
        }
      }
    }
    for (const auto& entry : enum_table(E{}))
      names += std::string(names.empty() ? "" : ", ") + '"' + entry.name + '"';
    fail(path, j, "one of " + names);
  }
  // A nested struct: anything with a visit() overload.
  template <typename T, std::enable_if_t<std::is_class_v<T>, int> = 0>
  static auto read(const nlohmann::json& j, T& v, const std::string& path)
      -> decltype(visit(std::declval<JsonReader&>(), v), void()) {
    if (!j.is_object()) fail(path, j, "an object");
    JsonReader sub(j, path);
    visit(sub, v);
    sub.finish();
  }

  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> seen_;
};

/// Writes a struct into a JSON object through its visit() function.
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json& object) : object_(object) {}

  template <typename T>
  void operator()(const char* key, const T& field, const fields::Rule& = fields::kFinite) {
    object_[key] = write(field);
  }

 private:
  static nlohmann::json write(double v) { return v; }
  static nlohmann::json write(int v) { return v; }
  static nlohmann::json write(std::uint64_t v) { return v; }
  static nlohmann::json write(bool v) { return v; }
  static nlohmann::json write(const std::string& v) { return v; }
  template <int N>
  static nlohmann::json write(const Eigen::Matrix<double, N, 1>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < N; ++i) a.push_back(v[i]);
    return a;
  }
  template <typename T>
  static nlohmann::json write(const std::optional<T>& v) {
    return v ? write(*v) : nlohmann::json(nullptr);
  }
  template <typename T>
  static nlohmann::json write(const std::vector<T>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& item : v) a.push_back(write(item));
    return a;
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static nlohmann::json write(E v) {
    for (const auto& entry : enum_table(E{}))
      if (entry.value == v) return entry.name;
    throw ConfigError("enum value without a name");
  }
  template <typename T, std::enable_if_t<std::is_class_v<T>, int> = 0>
  static auto write(const T& v)
      -> decltype(visit(std::declval<JsonWriter&>(), const_cast<T&>(v)), nlohmann::json()) {
    nlohmann::json o = nlohmann::json::object();
    JsonWriter sub(o);
    visit(sub, const_cast<T&>(v));
    return o;
  }

  nlohmann::json& object_;
};

/// Reads a config section into `value` (its current contents are the defaults) without
/// validating it; for a section whose fields the caller completes before validate_section().
template <typename T>
void read_fields(const nlohmann::json& j, const std::string& path, T& value) {
  JsonReader reader(j, path);
  visit(reader, value);
  reader.finish();
}

/// value.validate(), its std::invalid_argument rethrown as a ConfigError.
template <typename T>
void validate_section(const T& value) {
  try {
    value.validate();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

/// A config section: read_fields() then validate_section().
template <typename T>
T read_section(const nlohmann::json& j, const std::string& path, T value = T{}) {
  read_fields(j, path, value);
  validate_section(value);
  return value;
}

/// Every field of a section as JSON (defaults included): read_section() of it gives it back.
template <typename T>
nlohmann::json write_section(const T& value) {
  nlohmann::json j = nlohmann::json::object();
  JsonWriter writer(j);
  visit(writer, const_cast<T&>(value));  // the writer only reads
  return j;
}

/// Reads the whole JSON file at path; errors name the file (and line for syntax errors).
nlohmann::json read_json_file(const std::string& path);

}  // namespace wabench::config
