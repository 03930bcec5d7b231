#pragma once
// Every number of a JSON config, for tests that walk a whole field list.

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace wabench::test {

/// A number of a config: its JSON pointer and its dotted path as errors name it.
struct ConfigLeaf {
  std::string pointer;
  std::string path;
};

inline void numeric_leaves(const nlohmann::json& j, const std::string& pointer,
                           const std::string& path, std::vector<ConfigLeaf>& out) {
  if (j.is_object()) {
    for (const auto& item : j.items())
      numeric_leaves(item.value(), pointer + "/" + item.key(),
                     path.empty() ? item.key() : path + "." + item.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      numeric_leaves(j[i], pointer + "/" + std::to_string(i), path + "[" + std::to_string(i) + "]",
                     out);
  } else if (j.is_number()) {
    out.push_back({pointer, path});
  }
}

/// Sets each number in turn to -1e300 and 1e300 and reads the config with `read` (returns the
/// error message, empty if accepted). Returns the messages that do not name the field set, and
/// counts the refused settings in `refused`.
template <typename Read>
std::vector<std::string> errors_naming_another_field(const nlohmann::json& config,
                                                     const std::string& root, Read read,
                                                     int& refused, std::size_t& leaves) {
  std::vector<ConfigLeaf> all;
  numeric_leaves(config, "", root, all);
  leaves = all.size();
  refused = 0;
  std::vector<std::string> wrong;
  for (const auto& leaf : all) {
    for (const double extreme : {-1e300, 1e300}) {
      nlohmann::json j = config;
      j[nlohmann::json::json_pointer(leaf.pointer)] = extreme;
      const std::string msg = read(j);
      if (msg.empty()) continue;
      ++refused;
      if (msg.find(leaf.path) == std::string::npos)
        wrong.push_back("set " + leaf.path + " = " + (extreme < 0 ? "-1e300" : "1e300") + ": " +
                        msg);
    }
  }
  return wrong;
}

}  // namespace wabench::test
