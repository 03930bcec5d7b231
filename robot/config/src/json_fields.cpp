#include "robot/config/json_fields.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace wabench::config {

JsonReader::JsonReader(const nlohmann::json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) fail(path_, object_, "an object");
}

const nlohmann::json* JsonReader::find(const char* key) {
  seen_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

void JsonReader::finish() const {
  for (const auto& item : object_.items()) {
    if (seen_.count(item.key()) == 0) {
      std::string known;
      for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
      throw ConfigError("unknown key " + child(item.key().c_str()) + " (known keys here: " + known +
                        ")");
    }
  }
}

void JsonReader::fail(const std::string& path, const nlohmann::json& value,
                      const std::string& expected) {
  throw ConfigError("invalid value at " + path + ": got " + value.dump() + ", expected " +
                    expected);
}

void JsonReader::read(const nlohmann::json& j, double& v, const std::string& path) {
  if (!j.is_number()) fail(path, j, "a number");
  v = j.get<double>();
  if (!std::isfinite(v)) fail(path, j, "a finite number");
}

void JsonReader::read(const nlohmann::json& j, int& v, const std::string& path) {
  if (!j.is_number_integer()) fail(path, j, "an integer");
  const auto wide = j.get<long long>();
  if (wide < -2147483647LL || wide > 2147483647LL) fail(path, j, "a 32-bit integer");
  v = static_cast<int>(wide);
}

void JsonReader::read(const nlohmann::json& j, std::uint64_t& v, const std::string& path) {
  if (!(j.is_number_unsigned() || (j.is_number_integer() && j.get<long long>() >= 0)))
    fail(path, j, "an integer >= 0");
  v = j.get<std::uint64_t>();
}

void JsonReader::read(const nlohmann::json& j, bool& v, const std::string& path) {
  if (!j.is_boolean()) fail(path, j, "true or false");
  v = j.get<bool>();
}

void JsonReader::read(const nlohmann::json& j, std::string& v, const std::string& path) {
  if (!j.is_string()) fail(path, j, "a string");
  v = j.get<std::string>();
}

nlohmann::json read_json_file(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw ConfigError(path + " is a folder: expected a JSON file");
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot open config file " + path);
  // A key given twice in one object would silently keep the last value: refuse it, naming
  // its path. Per open object: the keys seen and the key being read.
  struct Level {
    std::set<std::string> keys;
    std::string key;
  };
  std::vector<Level> levels;
  std::string duplicate;
  const auto path_of = [&levels](const std::string& last) {
    std::string p;
    for (const Level& l : levels)
      if (!l.key.empty() && &l != &levels.back()) p += l.key + ".";
    return p + last;
  };
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) levels.emplace_back();
    if (event == E::object_end && !levels.empty()) levels.pop_back();
    if (event == E::key && !levels.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!levels.back().keys.insert(key).second && duplicate.empty()) duplicate = path_of(key);
      levels.back().key = key;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in, check, true, /*ignore_comments=*/false);
  } catch (const nlohmann::json::exception& e) {
    // Syntax errors name the line; a number too large for a double (1e999) is one too.
    throw ConfigError("config file " + path + " is not valid JSON: " + e.what());
  }
  if (!duplicate.empty())
    throw ConfigError("config file " + path + ": key " + duplicate +
                      " is given twice; give each key once");
  return j;
}

}  // namespace wabench::config
