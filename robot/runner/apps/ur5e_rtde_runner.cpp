// ur5e_rtde_runner: drives a UR5e (or the virtual UR5e of `wabench serve`) through the task with
// the same controller library and JSON config as `wabench run`. Exit codes: 0 task done, 1
// stopped for another reason (safety, fault, signal, connection), 2 bad config or option, 3
// setup failed (connection, NOT_FOUND / IN_USE, refused START, program upload): nothing commanded.
#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "robot/config/controller_config.hpp"
#include "robot/rtde/error.hpp"
#include "robot/runner/runner.hpp"

namespace {
wabench::runner::Ur5eRunner* g_runner = nullptr;
void on_signal(int) {
  if (g_runner != nullptr) g_runner->request_stop();
}

// A relative file name in the config is relative to the config file's folder, not the caller's.
void resolve_relative(std::string& path, const std::string& config_path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return;
  path = (std::filesystem::path(config_path).parent_path() / path).lexically_normal().string();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs the wrench-aware admittance task on a UR5e over RTDE"};
  std::string config_path;
  std::string host;
  int rtde_port = 0;
  int script_port = 0;
  wabench::runner::RunnerOptions options;
  app.add_option("config", config_path, "trial config (JSON): its controller and runner sections")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--host", host, "robot address (overrides runner.robot_host)");
  app.add_option("--rtde-port", rtde_port, "RTDE port (overrides runner.rtde_port)");
  app.add_option("--script-port", script_port, "script port (overrides runner.script_port)");
  app.add_option("--trace", options.trace_path, "trace.csv to write as it goes");
  app.add_flag("--dry-run", options.dry_run, "read and compute, but command zero");
  app.add_option("--max-duration", options.max_duration_s, "stop after this robot time [s]");
  app.add_option("--realtime-priority", options.realtime_priority,
                 "SCHED_FIFO priority 1-99 for the control loop (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or a missing config file exits 2, like a bad config.
    return app.exit(e) == 0 ? 0 : 2;
  }

  wabench::controller::ControllerParams controller;
  wabench::runner::RunnerParams runner;
  try {
    const auto j = wabench::config::read_json_file(config_path);
    wabench::config::check_trial_config_sections(j, config_path);
    if (j.contains("controller"))
      controller = wabench::config::controller_params_from_json(j.at("controller"));
    if (j.contains("runner")) runner = wabench::runner::runner_params_from_json(j.at("runner"));
    resolve_relative(runner.gripper.urcap_preamble_file, config_path);
    resolve_relative(runner.script_file, config_path);
    if (!host.empty()) runner.robot_host = host;
    if (rtde_port != 0) runner.rtde_port = rtde_port;
    if (script_port != 0) runner.script_port = script_port;
    runner.validate();
    wabench::runner::check_control_period(runner, controller);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  try {
    wabench::runner::Ur5eRunner r(controller, runner, options);
    g_runner = &r;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto result = r.run();
    g_runner = nullptr;
    std::cerr << "ended: " << wabench::runner::stop_reason_name(result.reason) << " ("
              << result.message << ") after " << result.cycles << " cycles, arm "
              << (result.arm_still ? "still" : "NOT confirmed still") << "\n";
    return result.reason == wabench::runner::StopReason::kDone ? 0 : 1;
  } catch (const wabench::runner::SetupFailure& e) {
    // run() throws SetupFailure only before any command left.
    std::cerr << "error: " << e.what() << "\nsetup failed; nothing was commanded\n";
    return 3;
  } catch (const std::exception& e) {
    // Anything else: a defect; whether the arm moved is unknown, so say so.
    std::cerr << "error: " << e.what()
              << "\nthe runner ended unexpectedly; the robot program's watchdog stops the arm\n";
    return 1;
  }
}
