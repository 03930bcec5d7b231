#include "robot/trace/run_files.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "wabench_build_info.hpp"

namespace wabench::trace {

namespace {

using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

DigestContext sha256_context() {
  DigestContext ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  return ctx;
}

std::string digest_hex(EVP_MD_CTX* ctx) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(ctx, digest, &length) != 1) throw std::runtime_error("SHA-256 failed");
  static const char* const kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

}  // namespace

std::string sha256_hex(const std::string& data) {
  const DigestContext ctx = sha256_context();
  if (EVP_DigestUpdate(ctx.get(), data.data(), data.size()) != 1)
    throw std::runtime_error("SHA-256 failed");
  return digest_hex(ctx.get());
}

std::string sha256_file_hex(const std::string& path) {
  const DigestContext ctx = sha256_context();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<char> block(1 << 20);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n > 0 && EVP_DigestUpdate(ctx.get(), block.data(), n) != 1)
      throw std::runtime_error("SHA-256 failed");
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return digest_hex(ctx.get());
}

std::string config_hash(const nlohmann::json& config) {
  return sha256_hex(config.dump());
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot move " + tmp + " to " + path + ": " + std::strerror(errno));
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) {
  write_text_atomic(path, j.dump(2) + "\n");
}

const BuildInfo& build_info() {
  static const BuildInfo info{WABENCH_VERSION_STRING, WABENCH_BUILD_TYPE, WABENCH_COMPILER};
  return info;
}

}  // namespace wabench::trace

namespace wabench::trace {

RunFolderLock::RunFolderLock(const std::string& folder) {
  const std::string path = folder + "/.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char pid[32] = {0};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      const std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "?";
      throw RunFolderBusy("run folder " + folder + " is being written by another process (pid " +
                          holder + "); wait for it to end or choose another --out");
    }
    throw std::runtime_error("cannot lock " + path + ": " + std::strerror(err));
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The lock holds without the pid; only the busy message loses it.
  }
}

RunFolderLock::~RunFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

std::unique_ptr<RunFolderLock> claim_run_folder(const std::string& dir, const std::string& option,
                                                const std::string& why) {
  namespace fs = std::filesystem;
  const std::string refused = option + " " + dir + " exists and is not an empty folder; " +
                              (why.empty() ? "" : why + ": ") + "choose another " + option;
  if (fs::exists(dir) && !fs::is_directory(dir)) throw std::invalid_argument(refused);
  fs::create_directories(dir);
  auto lock = std::make_unique<RunFolderLock>(dir);
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename() != ".lock") throw std::invalid_argument(refused);
  return lock;
}

}  // namespace wabench::trace
