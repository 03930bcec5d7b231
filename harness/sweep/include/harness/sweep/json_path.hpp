#pragma once
/// Paths into a JSON config, as sweep axes name fields:
/// "controller.admittance.stiffness_N_per_m[0]".

#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace wabench::harness {

/// One step of a path: an object key or an array index.
using PathToken = std::variant<std::string, std::size_t>;

/// Parses "a.b[2].c"; throws config::ConfigError naming the path if malformed.
std::vector<PathToken> parse_json_path(const std::string& path);

/// The value at path in j; throws ConfigError naming the path and the first missing step.
const nlohmann::json& json_at(const nlohmann::json& j, const std::string& path);

/// Replaces the value at path (which must exist) with value; throws ConfigError if the path does
/// not exist or the value's JSON type differs from the one there (numbers are one type).
void json_set(nlohmann::json& j, const std::string& path, const nlohmann::json& value);

}  // namespace wabench::harness
