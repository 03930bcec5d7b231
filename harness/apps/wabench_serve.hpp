#pragma once
// `wabench serve`: the Bullet simulation of a trial config served as a virtual UR5e over RTDE on
// loopback, in real time at 500 Hz, with optional fault injection.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace wabench::apps {

/// Registers the serve subcommand on `app`; after parsing, run() it if chosen().
class ServeCommand {
 public:
  explicit ServeCommand(CLI::App& app);
  /// The subcommand was given on the command line.
  bool chosen() const { return command_->parsed(); }
  /// Serves until SIGINT/SIGTERM, --duration or (--exit-after-program) the program's end.
  /// Returns the exit code: 0, 2 for bad input (naming the option or config key), 1 otherwise.
  int run() const;

 private:
  CLI::App* command_ = nullptr;
  std::string config_path_;
  int rtde_port_ = 30004;
  int script_port_ = 30002;
  int gripper_port_ = 63352;  // used only when --port-gripper is given
  std::uint64_t seed_ = 0;
  std::vector<std::string> faults_;
  std::vector<std::string> not_found_;
  std::vector<std::string> in_use_;
  bool refuse_start_ = false;
  bool fieldbus_ = false;
  std::string controller_version_ = "5.15.0";
  double duration_s_ = 0.0;
  bool exit_after_program_ = false;
  int realtime_priority_ = 0;
};

}  // namespace wabench::apps
