#pragma once
// A child process for the end-to-end tests: argv as given, stdout into a pipe read on demand,
// stderr into a file. Killed (SIGKILL, by its pid) if the test leaves it running.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace wabench::harness::test {

class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& stderr_path)
      : stderr_path_(stderr_path) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe() failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out_fd_ = fds[0];
    if (rc != 0) {
      ::close(out_fd_);
      throw std::runtime_error("cannot start " + argv[0]);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(out_fd_);
  }

  /// Reads stdout until a full line is available or `timeout`; the line without its newline,
  /// or an empty string on timeout or end of stream.
  std::string read_line(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto eol = out_.find('\n', consumed_);
      if (eol != std::string::npos) {
        std::string line = out_.substr(consumed_, eol - consumed_);
        consumed_ = eol + 1;
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !read_some(static_cast<int>(left.count()))) return {};
    }
  }

  /// Waits for the exit (reading stdout meanwhile) up to `timeout`; the exit code, or -1 if it
  /// is still running (then killed), -2 if it died of a signal.
  int wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        done_ = true;
        return -1;
      }
      if (eof_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));  // stdout closed: poll exit
      } else {
        read_some(20);
      }
    }
    while (!eof_ && read_some(0)) {
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -2;
  }

  /// Sends `sig` to the child (by its pid).
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }

  /// Everything read from stdout so far.
  const std::string& out() const { return out_; }
  /// The stderr file's contents.
  std::string err() const {
    std::ifstream in(stderr_path_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  bool running() {
    if (done_) return false;
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) done_ = true;
    return !done_;
  }
  // Reads what stdout has within `timeout_ms`; false at end of stream or timeout.
  bool read_some(int timeout_ms) {
    pollfd p{out_fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[4096];
    const ssize_t n = ::read(out_fd_, buf, sizeof buf);
    if (n <= 0) {
      eof_ = n == 0;
      return false;
    }
    out_.append(buf, static_cast<std::size_t>(n));
    return true;
  }

  std::string stderr_path_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int status_ = 0;
  bool done_ = false;
  bool eof_ = false;
  std::string out_;
  std::size_t consumed_ = 0;
};

}  // namespace wabench::harness::test
