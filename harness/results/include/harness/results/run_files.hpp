#pragma once
/// Files of a run folder: JSON written atomically, the config hash, the program's build identity.

#include <nlohmann/json.hpp>
#include <string>

namespace wabench::harness {

inline constexpr int kResultSchemaVersion = 1;

/// SHA-256 of data, lower-case hex.
std::string sha256_hex(const std::string& data);

/// Hash of a resolved config: SHA-256 of its compact dump (nlohmann orders object keys, so equal
/// configs hash equally whatever their key order in the source file).
std::string config_hash(const nlohmann::json& config);

/// Writes j (indented) to path through a temporary file and a rename, so readers never see a
/// half-written file. Throws std::runtime_error naming the path.
void write_json_atomic(const std::string& path, const nlohmann::json& j);

/// What built this program.
struct BuildInfo {
  std::string version;     ///< project version and git description, e.g. "0.1.0+g1a2b3c4"
  std::string build_type;  ///< CMAKE_BUILD_TYPE
  std::string compiler;    ///< compiler id and version
};
const BuildInfo& build_info();

}  // namespace wabench::harness
