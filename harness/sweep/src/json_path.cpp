#include "harness/sweep/json_path.hpp"

#include <cctype>

#include "robot/config/json_fields.hpp"

namespace wabench::harness {
namespace {

using config::ConfigError;

std::string kind(const nlohmann::json& j) {
  if (j.is_number()) return "a number";
  if (j.is_boolean()) return "true or false";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}

bool same_kind(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) return !(a.is_number_integer() && !b.is_number_integer());
  if (a.is_null()) return b.is_null() || b.is_array() || b.is_number();  // optional fields
  return a.type() == b.type();
}

nlohmann::json* walk(nlohmann::json& j, const std::string& path) {
  nlohmann::json* at = &j;
  std::string where;
  for (const auto& token : parse_json_path(path)) {
    if (const auto* key = std::get_if<std::string>(&token)) {
      where += (where.empty() ? "" : ".") + *key;
      if (!at->is_object() || !at->contains(*key))
        throw ConfigError("unknown path " + path + ": no field " + where);
      at = &(*at)[*key];
    } else {
      const std::size_t i = std::get<std::size_t>(token);
      const std::string array = where;
      where += "[" + std::to_string(i) + "]";
      if (!at->is_array())
        throw ConfigError("unknown path " + path + ": " + array + " is not an array");
      if (i >= at->size())
        throw ConfigError("unknown path " + path + ": " + where + " is out of range (" + array +
                          " has " + std::to_string(at->size()) +
                          (at->size() == 1 ? " element)" : " elements)"));
      at = &(*at)[i];
    }
  }
  return at;
}

}  // namespace

std::vector<PathToken> parse_json_path(const std::string& path) {
  std::vector<PathToken> tokens;
  std::size_t i = 0;
  const auto bad = [&](const char* why) {
    throw ConfigError("malformed path \"" + path + "\": " + why);
  };
  if (path.empty()) bad("empty");
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) bad("unclosed or empty [ ]");
      std::size_t index = 0;
      for (std::size_t k = i + 1; k < close; ++k) {
        if (!std::isdigit(static_cast<unsigned char>(path[k]))) bad("index is not a number");
        index = index * 10 + static_cast<std::size_t>(path[k] - '0');
      }
      tokens.emplace_back(index);
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
    } else {
      const std::size_t end = path.find_first_of(".[", i);
      const std::string key =
          path.substr(i, end == std::string::npos ? std::string::npos : end - i);
      if (key.empty()) bad("empty key");
      tokens.emplace_back(key);
      i = end == std::string::npos ? path.size() : (path[end] == '.' ? end + 1 : end);
      if (end != std::string::npos && path[end] == '.' && i == path.size()) bad("trailing '.'");
    }
  }
  return tokens;
}

const nlohmann::json& json_at(const nlohmann::json& j, const std::string& path) {
  return *walk(const_cast<nlohmann::json&>(j), path);  // walk only reads here
}

void json_set(nlohmann::json& j, const std::string& path, const nlohmann::json& value) {
  nlohmann::json* at = walk(j, path);
  if (!same_kind(*at, value))
    throw ConfigError("wrong type for " + path + ": got " + value.dump() + ", expected " +
                      kind(*at));
  *at = value;
}

}  // namespace wabench::harness
