// ur5e_rtde_runner: drives a UR5e (or the virtual UR5e of `wabench serve`) through the task with
// the same controller library and JSON config as `wabench run`. Exit codes: 0 task done, 1
// stopped for another reason (safety, fault, signal, connection), 2 bad config or option, 3
// setup failed (connection, NOT_FOUND / IN_USE, refused START, program upload): nothing commanded.
//
// With --out DIR it writes a run folder as it goes: config.json (the config as run: controller
// and runner sections resolved, the rest as written), manifest.json (kind robot or
// robot-dry-run, the robot, versions, config hash, start time; the stop once it ended),
// trace.csv and timings.csv. `wabench metrics DIR` completes it.
//
// With --print-program it renders the robot program exactly as it would be sent (to stdout, or to
// --out FILE) and connects to nothing. A run folder keeps the program sent as program.script.
//
// With --identify-tool it runs the tool identification in place of the task (gripper empty:
// still, lift, the CoM window's excitation, back down) and prints the controller.tool snippet
// with its std; with --out DIR also as DIR/tool.json (manifest task "identify_tool").
#include <CLI/CLI.hpp>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "controller/tool_identification.hpp"
#include "robot/config/controller_config.hpp"
#include "robot/config/tool_identification.hpp"
#include "robot/rtde/error.hpp"
#include "robot/runner/robot_program.hpp"
#include "robot/runner/runner.hpp"
#include "robot/trace/run_files.hpp"
#include "robot/trace/trace_schema.hpp"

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

std::string utc_now() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return stamp;
}

// A robot run folder: created empty (or refused), locked while the run lasts, its manifest
// rewritten when the run ends.
class RobotRunFolder {
 public:
  RobotRunFolder(const std::string& dir, const nlohmann::json& config, bool dry_run,
                 const wabench::runner::RunnerParams& runner, const char* task,
                 const std::string& program)
      : dir_(dir) {
    lock_ = wabench::trace::claim_run_folder(dir, "--out", "a robot run is never overwritten");
    const auto& build = wabench::trace::build_info();
    wabench::trace::write_json_atomic(dir + "/config.json", config);
    // The program the runner sends, byte for byte.
    wabench::trace::write_text_atomic(dir + "/program.script", program);
    const auto& preamble = runner.gripper.urcap_preamble_file;
    const bool urcap = runner.gripper.interface == wabench::runner::GripperInterface::kRobotiqUrcap;
    manifest_ = {
        {"schema_version", wabench::trace::kResultSchemaVersion},
        {"kind", dry_run ? "robot-dry-run" : "robot"},
        {"task", task},
        {"config_hash", wabench::trace::config_hash(config)},
        // What ran: metrics, replay and twin refuse a config.json whose controller or
        // runner section is not this (a corrected scene is allowed).
        {"controller_hash", wabench::trace::config_hash(config.at("controller"))},
        {"runner_hash", wabench::trace::config_hash(config.at("runner"))},
        {"runner_version", build.version},
        {"program_version", build.version},
        {"build_type", build.build_type},
        {"compiler", build.compiler},
        {"trace_schema_version", wabench::trace::kTraceSchemaVersion},
        {"robot_host", runner.robot_host},
        {"rtde_port", runner.rtde_port},
        {"script_port", runner.script_port},
        {"program_sha256", wabench::trace::sha256_hex(program)},
        {"urcap_preamble_sha256",
         urcap ? nlohmann::json(wabench::trace::sha256_file_hex(preamble)) : nlohmann::json()},
        {"start_time", utc_now()},
        {"completed", false}};
    write();
  }
  std::string trace_path() const { return dir_ + "/trace.csv"; }
  std::string timings_path() const { return dir_ + "/timings.csv"; }
  void write_tool(const nlohmann::json& tool) const {
    wabench::trace::write_json_atomic(dir_ + "/tool.json", tool);
  }
  void ended(const wabench::runner::RunResult& r) {
    manifest_["controller_version"] = r.controller_version;
    manifest_["stop_reason"] = wabench::runner::stop_reason_name(r.reason);
    manifest_["stop_message"] = r.message;
    manifest_["cycles"] = r.cycles;
    manifest_["stop_cycle"] = r.stop_cycle;
    manifest_["robot_time_s"] = r.robot_time_s;
    manifest_["missed_periods"] = r.missed_periods;
    manifest_["resent_commands"] = r.resent_commands;
    manifest_["arm_still"] = r.arm_still;
    finish();
  }
  void failed(const std::string& stop_reason, const std::string& message) {
    manifest_["stop_reason"] = stop_reason;
    manifest_["stop_message"] = message;
    finish();
  }

 private:
  void finish() {
    manifest_["end_time"] = utc_now();
    manifest_["completed"] = true;
    write();
  }
  void write() { wabench::trace::write_json_atomic(dir_ + "/manifest.json", manifest_); }
  std::string dir_;
  std::unique_ptr<wabench::trace::RunFolderLock> lock_;
  nlohmann::json manifest_;
};
// The identification's snippet to stdout and into the folder's tool.json; false without one.
bool report_tool(const wabench::controller::ToolIdentifier& identifier,
                 const wabench::controller::ToolIdentificationParams& params,
                 const RobotRunFolder* folder) {
  if (!identifier.estimate().valid) {
    std::cerr << "the tool identification did not finish (stage "
              << wabench::controller::tool_id_stage_name(identifier.stage()) << "): no estimate\n";
    return false;
  }
  const nlohmann::json tool = wabench::config::tool_snippet(identifier.estimate(), params);
  std::cout << tool.dump(2) << "\n";
  if (folder != nullptr) folder->write_tool(tool);
  return true;
}

// --print-program: the program to stdout, or to a new file (an existing one is never replaced).
int print_program(const std::string& program, const std::string& out_file) {
  if (out_file.empty()) {
    std::cout << program;
    return 0;
  }
  if (std::filesystem::exists(out_file))
    throw std::invalid_argument("--out " + out_file +
                                " exists; --print-program writes a new file: choose another");
  wabench::trace::write_text_atomic(out_file, program);
  return 0;
}

// The command line, checked as it is parsed (each value in its range, exit 2 naming it).
struct CommandLine {
  std::string config_path;
  std::string host;
  int rtde_port = 0;
  int script_port = 0;
  std::string out_dir;
  bool print_program = false;
  bool identify_tool = false;
  wabench::controller::ToolIdentificationParams tool_id;
  wabench::runner::RunnerOptions options;
};

void add_options(CLI::App& app, CommandLine& c) {
  app.add_option("config", c.config_path, "trial config (JSON): its controller and runner sections")
      ->required()
      ->check(CLI::ExistingFile);
  const CLI::Validator non_empty(
      [](std::string& value) { return value.empty() ? std::string("an empty host") : ""; },
      "non-empty");
  app.add_option("--host", c.host, "robot address (overrides runner.robot_host)")->check(non_empty);
  app.add_option("--rtde-port", c.rtde_port, "RTDE port (overrides runner.rtde_port)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--script-port", c.script_port, "script port (overrides runner.script_port)")
      ->check(CLI::Range(1, 65535));
  auto* trace_option =
      app.add_option("--trace", c.options.trace_path, "trace.csv to write as it goes");
  app.add_option("--out", c.out_dir,
                 "run folder to write (config.json, manifest.json, program.script, trace.csv, "
                 "timings.csv); complete it with `wabench metrics DIR`. With --print-program: "
                 "the file to write the program to")
      ->excludes(trace_option);
  app.add_flag("--dry-run", c.options.dry_run, "read and compute, but command zero");
  app.add_flag("--print-program", c.print_program,
               "print the robot program exactly as it would be sent (to --out FILE if given) and "
               "connect to nothing");
  app.add_flag("--identify-tool", c.identify_tool,
               "identify the tool (controller.tool mass and CoM), gripper empty, in place of the "
               "task: still, lift, the CoM window's excitation, back down");
  wabench::config::add_tool_id_options(app, c.tool_id);
  app.add_option("--max-duration", c.options.max_duration_s,
                 "stop after this robot time [s] (one control period to 10^6 s)")
      ->check(CLI::Range(0.002, 1e6));
  app.add_option("--realtime-priority", c.options.realtime_priority,
                 "SCHED_FIFO priority 1-99 for the control loop (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs the wrench-aware admittance task on a UR5e over RTDE"};
  CommandLine cli;
  add_options(app, cli);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or a missing config file exits 2, like a bad config.
    return app.exit(e) == 0 ? 0 : 2;
  }

  wabench::controller::ControllerParams controller;
  wabench::runner::RunnerParams runner;
  std::optional<RobotRunFolder> folder;
  try {
    const auto j = wabench::config::read_json_file(cli.config_path);
    wabench::config::check_trial_config_sections(j, cli.config_path);
    if (j.contains("controller"))
      controller = wabench::config::controller_params_from_json(j.at("controller"));
    if (j.contains("runner")) runner = wabench::runner::runner_params_from_json(j.at("runner"));
    resolve_relative(runner.gripper.urcap_preamble_file, cli.config_path);
    resolve_relative(runner.script_file, cli.config_path);
    if (!cli.host.empty()) runner.robot_host = cli.host;
    if (cli.rtde_port != 0) runner.rtde_port = cli.rtde_port;
    if (cli.script_port != 0) runner.script_port = cli.script_port;
    runner.validate();
    wabench::runner::check_control_period(runner, controller);
    // The simulator's sections too: a run that metrics, replay and twin could not read is
    // refused before anything moves.
    wabench::config::check_trial_config_schema(j, cli.config_path);
    if (!cli.options.trace_path.empty() && std::filesystem::exists(cli.options.trace_path))
      throw std::invalid_argument("--trace " + cli.options.trace_path +
                                  " exists; a recorded trace is never overwritten: choose another");
    if (cli.identify_tool) cli.tool_id.validate(controller);
    // Rendered once: what --print-program prints, the folder keeps and the link sends.
    cli.options.program = wabench::runner::render_robot_program(runner);
    const std::string& program = cli.options.program;
    if (cli.print_program) return print_program(program, cli.out_dir);
    if (!cli.out_dir.empty()) {
      // The config as run: what a replay or a twin needs to repeat it.
      nlohmann::json as_run = j;
      as_run["controller"] = wabench::config::to_json(controller);
      as_run["runner"] = wabench::runner::to_json(runner);
      folder.emplace(cli.out_dir, as_run, cli.options.dry_run, runner,
                     cli.identify_tool ? "identify_tool" : "pick_place", program);
      cli.options.trace_path = folder->trace_path();
      cli.options.timings_path = folder->timings_path();
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  try {
    wabench::runner::Ur5eRunner r(controller, runner, cli.options);
    g_runner = &r;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::optional<wabench::controller::ToolIdentifier> identifier;
    if (cli.identify_tool) identifier.emplace(controller, cli.tool_id);
    const auto result = identifier ? r.run(*identifier) : r.run();
    g_runner = nullptr;
    if (folder) folder->ended(result);
    if (identifier && !report_tool(*identifier, cli.tool_id, folder ? &*folder : nullptr)) return 1;
    std::cerr << "ended: " << wabench::runner::stop_reason_name(result.reason) << " ("
              << result.message << ") after " << result.cycles << " cycles, arm "
              << (result.arm_still ? "still" : "NOT confirmed still") << "\n";
    return result.reason == wabench::runner::StopReason::kDone ? 0 : 1;
  } catch (const wabench::runner::SetupFailure& e) {
    // run() throws SetupFailure only before any command left.
    std::cerr << "error: " << e.what() << "\nsetup failed; nothing was commanded\n";
    if (folder) folder->failed("setup_failed", e.what());
    return 3;
  } catch (const std::exception& e) {
    // Anything else: a defect; whether the arm moved is unknown, so say so.
    std::cerr << "error: " << e.what()
              << "\nthe runner ended unexpectedly; the robot program's watchdog stops the arm\n";
    if (folder) folder->failed("internal_error", e.what());
    return 1;
  }
}
