#pragma once
// The one shape of a wabench subcommand: a class whose constructor adds the subcommand and its
// options to the app, and whose run() does the work once the command line is parsed. wabench.cpp
// keeps the table of them (the order `wabench --help` lists them in); main() parses, finds the
// chosen one and runs it through run_command().
//
// Errors: run() throws. std::invalid_argument (config::ConfigError among them) is bad input and
// exits 2; any other std::exception exits 1; either way "error: <what>" goes to stderr. run()
// itself returns 0, 1 for a failed check (a regression, a replay that differs, a twin out of
// bounds), or 128 + the signal for a sweep stopped by SIGINT / SIGTERM.

#include <CLI/CLI.hpp>
#include <memory>

namespace wabench::apps {

/// Exit code of a bad option, argument or config value.
inline constexpr int kExitBadInput = 2;

class Command {
 public:
  virtual ~Command() = default;
  Command(const Command&) = delete;
  Command& operator=(const Command&) = delete;

  /// The subcommand was given on the command line.
  bool chosen() const { return command_->parsed(); }
  /// Runs the parsed subcommand: its exit code; throws on bad input or failure (see above).
  virtual int run() = 0;

 protected:
  /// Adds the subcommand `name` to app; the derived constructor adds its options to command_.
  Command(CLI::App& app, const char* name, const char* description)
      : command_(app.add_subcommand(name, description)) {}

  CLI::App* command_;
};

/// Makes a command on app: one row of the table in wabench.cpp.
using CommandFactory = std::unique_ptr<Command> (*)(CLI::App& app);

// The factories, one per subcommand, by file.
// commands_sweep.cpp
std::unique_ptr<Command> make_run_command(CLI::App& app);
std::unique_ptr<Command> make_sweep_command(CLI::App& app);
std::unique_ptr<Command> make_merge_command(CLI::App& app);
std::unique_ptr<Command> make_compare_command(CLI::App& app);
// commands_bench.cpp
std::unique_ptr<Command> make_bench_command(CLI::App& app);
// commands_recorded.cpp
std::unique_ptr<Command> make_sensor_noise_command(CLI::App& app);
std::unique_ptr<Command> make_metrics_command(CLI::App& app);
std::unique_ptr<Command> make_replay_command(CLI::App& app);
std::unique_ptr<Command> make_twin_command(CLI::App& app);
// commands_tool.cpp
std::unique_ptr<Command> make_identify_tool_command(CLI::App& app);
// commands_schema.cpp
std::unique_ptr<Command> make_schema_command(CLI::App& app);
// wabench_serve.cpp
std::unique_ptr<Command> make_serve_command(CLI::App& app);

}  // namespace wabench::apps
