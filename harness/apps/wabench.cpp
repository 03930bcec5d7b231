// wabench: runs the controller library against the Bullet simulation - one trial (run), Monte
// Carlo sweeps on all cores (sweep), shard merging (merge), comparing two runs (compare),
// throughput at several thread counts (bench), the virtual UR5e over RTDE (serve), the wrist
// sensor's noise and drift from a still stretch of a trace (sensor-noise), and recorded runs:
// their metrics (metrics), open-loop replay (replay) and simulated twin (twin); the tool's mass
// and CoM identified by the CoM window's motion (identify-tool); the trial config's JSON Schema
// (schema).
//
// Each subcommand is a Command (command.hpp) in the table below; a new one is a class with its
// options and run(), and a row here.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "command.hpp"

namespace wabench::apps {
namespace {

// Every subcommand, in the order `wabench --help` lists them.
constexpr CommandFactory kCommands[] = {
    make_run_command,            // commands_sweep.cpp
    make_sweep_command,          // commands_sweep.cpp
    make_merge_command,          // commands_sweep.cpp
    make_serve_command,          // wabench_serve.cpp
    make_compare_command,        // commands_sweep.cpp
    make_bench_command,          // commands_bench.cpp
    make_sensor_noise_command,   // commands_recorded.cpp
    make_metrics_command,        // commands_recorded.cpp
    make_replay_command,         // commands_recorded.cpp
    make_twin_command,           // commands_recorded.cpp
    make_identify_tool_command,  // commands_tool.cpp
    make_schema_command,         // commands_schema.cpp
};

int run_command(Command& command) {
  try {
    return command.run();
  } catch (const std::invalid_argument& e) {  // ConfigError too: every bad input exits 2
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace
}  // namespace wabench::apps

int main(int argc, char** argv) {
  namespace apps = wabench::apps;
  CLI::App app{"wabench: wrench-aware admittance control against a Bullet UR5e simulation"};
  app.require_subcommand(1);
  std::vector<std::unique_ptr<apps::Command>> commands;
  for (const apps::CommandFactory make : apps::kCommands) commands.push_back(make(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or argument exits 2, like a bad config.
    return app.exit(e) == 0 ? 0 : apps::kExitBadInput;
  }
  for (const auto& command : commands)
    if (command->chosen()) return apps::run_command(*command);
  return apps::kExitBadInput;  // not reached: the parse requires one subcommand
}
