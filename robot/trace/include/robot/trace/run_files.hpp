#pragma once
/// Files of a run folder: JSON written atomically, the config hash, the program's build identity.

#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace wabench::trace {

inline constexpr int kResultSchemaVersion = 4;

/// SHA-256 of data, lower-case hex.
std::string sha256_hex(const std::string& data);
/// The same of a file's bytes, read a block at a time.
std::string sha256_file_hex(const std::string& path);

/// Hash of a resolved config: SHA-256 of its compact dump (nlohmann orders object keys, so equal
/// configs hash equally whatever their key order in the source file).
std::string config_hash(const nlohmann::json& config);

/// Writes j (indented) to path through a temporary file and a rename, so readers never see a
/// half-written file. Throws std::runtime_error naming the path.
void write_json_atomic(const std::string& path, const nlohmann::json& j);

/// Writes text to path through a temporary file and a rename (like write_json_atomic).
void write_text_atomic(const std::string& path, const std::string& text);

/// An exclusive kernel lock (flock) on `<folder>/.lock`, held while the object lives: one writer
/// per run folder. The kernel releases it when the holder exits or dies, so no stale lock
/// survives a crash and a requeued task can take it again. The holder's pid is written into the
/// file. Throws RunFolderBusy (naming the holder's pid) when another process holds it, and
/// std::runtime_error naming the path if the file cannot be created.
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::string& folder);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Another process writes the run folder.
class RunFolderBusy : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A new run folder, created if absent and locked before it is checked: of two writers one gets
/// it, the other is refused (RunFolderBusy, or std::invalid_argument once the first one's files
/// are there). A file, or a folder holding anything but the lock, is refused: "<option> <dir>
/// exists and is not an empty folder; [<why>: ]choose another <option>".
std::unique_ptr<RunFolderLock> claim_run_folder(const std::string& dir, const std::string& option,
                                                const std::string& why = "");

/// What built this program.
struct BuildInfo {
  std::string version;     ///< project version and git description, e.g. "0.1.0+g1a2b3c4"
  std::string build_type;  ///< CMAKE_BUILD_TYPE
  std::string compiler;    ///< compiler id and version
};
const BuildInfo& build_info();

}  // namespace wabench::trace
