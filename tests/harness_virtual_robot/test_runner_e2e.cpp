// ur5e_rtde_runner against `wabench serve` as separate processes over loopback, as a user runs
// them: the representative pick-and-place (sweeps/virtual_ur5e.json, which is
// sweeps/paper_representative.json plus a runner section) completes, and with the ideal sensor
// and the same seed its horizontal CoM estimate agrees with `wabench run`'s within 0.03 mm, the
// register round trip measured from the runner's trace and modelled as
// trial.command_latency_cycles. Also: a fault from `wabench serve --fault` and the setup faults
// end the runner with a non-zero exit and a message, before anything is commanded.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "e2e_support.hpp"
#include "harness/hardware/twin.hpp"
#include "harness/trial/trial_config.hpp"
#include "process.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/run_files.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

const std::string kWabench = WABENCH_BIN_DIR "/wabench";
const std::string kRunner = WABENCH_BIN_DIR "/ur5e_rtde_runner";

void write_json(const std::string& path, const json& j) {
  std::ofstream(path) << j.dump(2) << "\n";
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The e2e config: ideal sensor; a runner policy loose enough that a shared CI machine stalling a
// process for a few ms does not stop the task (the fault tests check the default policy).
json e2e_config() {
  json j = test::virtual_ur5e_config();
  j["sensor"] = {{"preset", "ideal"}};
  j["runner"]["safety"]["max_missed_packages"] = 25;
  j["runner"]["watchdog_hz"] = 20;
  j["runner"]["stale_cycles"] = 25;
  return j;
}

struct Ports {
  std::string rtde;
  std::string script;
};

// Starts `wabench serve` on free ports and reads them from its first line.
Ports start_serve(test::Process& serve) {
  const std::string line = serve.read_line(30s);
  std::smatch m;
  static const std::regex kPorts(R"(RTDE on 127\.0\.0\.1:(\d+), script port 127\.0\.0\.1:(\d+))");
  if (!std::regex_search(line, m, kPorts)) {
    ADD_FAILURE() << "wabench serve did not report its ports; stdout: '" << line
                  << "' stderr: " << serve.err();
    return {};
  }
  return {m[1].str(), m[2].str()};
}

std::vector<std::string> serve_args(const std::string& config, std::vector<std::string> extra) {
  std::vector<std::string> a = {kWabench, "serve",         config, "--port-rtde",
                                "0",      "--port-script", "0"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// ur5e_rtde_runner with `config` against the ports a wabench serve reported.
std::vector<std::string> runner_args(const std::string& config, const Ports& ports,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {kRunner,    config,          "--rtde-port",
                                ports.rtde, "--script-port", ports.script};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

double last_value(const trace::CsvTable& t, const std::string& column) {
  return std::stod(t.rows.back()[t.column(column)]);
}

// Command round trip in cycles, from the runner's trace: the counter sent after the package of
// row i is i + 1, the echo in row j is what the robot program read in that cycle.
int median_round_trip_cycles(const trace::CsvTable& t) {
  const std::size_t echo = t.column("echoed_counter");
  const std::size_t phase = t.column("phase");
  std::vector<long> trips;
  for (std::size_t j = 0; j < t.rows.size(); ++j) {
    const long e = std::stol(t.rows[j][echo]);
    if (e <= 0 || t.rows[j][phase] == "done") continue;
    trips.push_back(static_cast<long>(j) + 1 - e);
  }
  if (trips.empty()) return -1;
  std::nth_element(trips.begin(), trips.begin() + static_cast<long>(trips.size() / 2), trips.end());
  return static_cast<int>(trips[trips.size() / 2]);
}

TEST(RunnerEndToEnd, VirtualUr5eConfigIsTheRepresentativeTrial) {
  // sweeps/virtual_ur5e.json copies the representative trial: keep the two equal.
  json a = resolve_trial_config(
      config::read_json_file(WABENCH_SOURCE_DIR "/sweeps/paper_representative.json"));
  json b = resolve_trial_config(test::virtual_ur5e_config());
  for (json* j : {&a, &b}) {
    j->erase("description");
    j->erase("runner");
  }
  EXPECT_EQ(a, b) << json::diff(a, b).dump(2);
}

TEST(RunnerEndToEnd, RepresentativeTaskAgreesWithWabenchRun) {
  const std::string dir = test::fresh_dir("representative");
  json config = e2e_config();
  write_json(dir + "/serve.json", config);

  test::Process serve(serve_args(dir + "/serve.json", {"--exit-after-program"}),
                      dir + "/serve.err");
  const Ports ports = start_serve(serve);
  ASSERT_FALSE(ports.rtde.empty());
  test::Process runner(
      runner_args(dir + "/serve.json", ports, {"--trace", dir + "/runner_trace.csv"}),
      dir + "/runner.err");
  const int runner_rc = runner.wait(120s);
  EXPECT_EQ(runner_rc, 0) << runner.err();
  EXPECT_NE(runner.err().find("ended: done (task done)"), std::string::npos) << runner.err();
  ASSERT_EQ(serve.wait(30s), 0) << serve.err();
  std::smatch verdict;
  const std::string serve_out = serve.out();
  ASSERT_TRUE(std::regex_search(serve_out, verdict, std::regex("payload 0: ([a-z ]+),")))
      << serve_out;

  const trace::CsvTable rt = trace::read_csv(dir + "/runner_trace.csv");
  ASSERT_GT(rt.rows.size(), 1000u);
  EXPECT_EQ(rt.rows.back()[rt.column("phase")], "done");
  const int round_trip = median_round_trip_cycles(rt);
  ASSERT_GE(round_trip, 1) << "no echoed counter in the runner's trace";

  // The same trial simulated by `wabench run`, the round trip as command latency: a command
  // computed from package k acts in cycle k + round_trip, i.e. round_trip - 1 cycles late.
  config["trial"]["command_latency_cycles"] = round_trip - 1;
  write_json(dir + "/run.json", config);
  test::Process run({kWabench, "run", dir + "/run.json", "--out", dir + "/run"}, dir + "/run.err");
  ASSERT_EQ(run.wait(120s), 0) << run.err();
  const trace::CsvTable st = trace::read_csv(dir + "/run/trace.csv");
  ASSERT_GT(st.rows.size(), 1000u);
  EXPECT_EQ(st.rows.back()[st.column("phase")], "done");

  for (const trace::CsvTable* t : {&rt, &st}) EXPECT_EQ(last_value(*t, "com_locked"), 1.0);
  const double dx = last_value(rt, "com_used_x_m") - last_value(st, "com_used_x_m");
  const double dy = last_value(rt, "com_used_y_m") - last_value(st, "com_used_y_m");
  std::printf(
      "round trip %d cycles; CoM estimate: runner (%.3f, %.3f) mm, wabench run (%.3f, "
      "%.3f) mm; difference %.4f mm\n",
      round_trip, 1e3 * last_value(rt, "com_used_x_m"), 1e3 * last_value(rt, "com_used_y_m"),
      1e3 * last_value(st, "com_used_x_m"), 1e3 * last_value(st, "com_used_y_m"),
      1e3 * std::hypot(dx, dy));
  // Measured 0.0047 and 0.0056 mm; 0.03 mm leaves room for a round trip that varies a cycle.
  EXPECT_LE(std::hypot(dx, dy), 3e-5);

  // The physics' verdict on the placement agrees too.
  const trace::CsvTable trials = trace::read_csv(dir + "/run/trials.csv");
  const bool run_balanced = std::stod(trials.rows.at(0)[trials.column("balanced")]) == 1.0;
  EXPECT_EQ(verdict[1].str() == "balanced on the support", run_balanced) << serve_out;
}

// The other two gripper interfaces (robotiq_urcap is the test above): the runner completes the
// task and the physics balances the block. robotiq_socket talks to `wabench serve
// --port-gripper`; tool_digital_output has no feedback and waits runner.gripper.assumed_travel_s.
TEST(RunnerEndToEnd, EachGripperInterfaceCompletesTheTask) {
  struct Case {
    const char* interface;
    std::vector<std::string> serve_extra;
  };
  for (const Case& c :
       {Case{"robotiq_socket", {"--port-gripper", "0"}}, Case{"tool_digital_output", {}}}) {
    SCOPED_TRACE(c.interface);
    const std::string dir = test::fresh_dir(std::string("gripper_") + c.interface);
    json config = e2e_config();
    config["runner"]["gripper"] = {{"interface", c.interface}};
    write_json(dir + "/serve.json", config);
    std::vector<std::string> extra = {"--exit-after-program"};
    extra.insert(extra.end(), c.serve_extra.begin(), c.serve_extra.end());
    test::Process serve(serve_args(dir + "/serve.json", extra), dir + "/serve.err");
    const std::string first_line = serve.read_line(30s);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        first_line, m,
        std::regex(R"(RTDE on 127\.0\.0\.1:(\d+), script port 127\.0\.0\.1:(\d+), gripper port )"
                   R"((127\.0\.0\.1:(\d+)|off))")))
        << first_line << serve.err();
    const Ports ports{m[1].str(), m[2].str()};
    if (m[4].matched) {
      config["runner"]["gripper"]["socket_host"] = "127.0.0.1";
      config["runner"]["gripper"]["socket_port"] = std::stoi(m[4].str());
    }
    write_json(dir + "/runner.json", config);
    test::Process runner(runner_args(dir + "/runner.json", ports), dir + "/runner.err");
    EXPECT_EQ(runner.wait(120s), 0) << runner.err();
    EXPECT_NE(runner.err().find("ended: done (task done)"), std::string::npos) << runner.err();
    ASSERT_EQ(serve.wait(30s), 0) << serve.err();
    EXPECT_NE(serve.out().find("payload 0: balanced on the support"), std::string::npos)
        << serve.out();
  }
}

TEST(RunnerEndToEnd, ProtectiveStopInjectedByServeStopsTheRunner) {
  const std::string dir = test::fresh_dir("serve_pstop");
  write_json(dir + "/serve.json", e2e_config());
  test::Process serve(serve_args(dir + "/serve.json", {"--fault", "protective_stop@1.5"}),
                      dir + "/serve.err");
  const Ports ports = start_serve(serve);
  ASSERT_FALSE(ports.rtde.empty());
  test::Process runner(runner_args(dir + "/serve.json", ports, {"--trace", dir + "/trace.csv"}),
                       dir + "/runner.err");
  EXPECT_EQ(runner.wait(60s), 1) << runner.err();
  EXPECT_NE(runner.err().find("stopping (safety_mode): the robot reports safety_mode 3 "
                              "(protective stop)"),
            std::string::npos)
      << runner.err();
  serve.signal(SIGTERM);
  EXPECT_EQ(serve.wait(10s), 0) << serve.err();
  EXPECT_NE(serve.err().find("fault protective_stop@1.5 injected"), std::string::npos)
      << serve.err();
  test::expect_intact_trace(dir + "/trace.csv", 1.5, false);
}

// A robot run folder recorded from `wabench serve` with `serve_config`, the runner given
// `runner_config` (the config a user writes: its scene is what they measured).
std::string record_run(const std::string& dir, const json& serve_config, const json& runner_config,
                       std::vector<std::string> runner_extra = {}) {
  write_json(dir + "/serve.json", serve_config);
  write_json(dir + "/runner.json", runner_config);
  test::Process serve(serve_args(dir + "/serve.json", {"--exit-after-program"}),
                      dir + "/serve.err");
  const Ports ports = start_serve(serve);
  if (ports.rtde.empty()) return "";
  runner_extra.insert(runner_extra.begin(), {"--out", dir + "/run"});
  test::Process runner(runner_args(dir + "/runner.json", ports, runner_extra), dir + "/runner.err");
  EXPECT_EQ(runner.wait(120s), 0) << runner.err();
  EXPECT_EQ(serve.wait(30s), 0) << serve.err();
  return dir + "/run";
}

// Runs a wabench command; its exit code, stdout in `out`.
int wabench(const std::string& dir, const std::vector<std::string>& args, std::string& out) {
  std::vector<std::string> a = {kWabench};
  a.insert(a.end(), args.begin(), args.end());
  test::Process p(a, dir + "/wabench.err");
  const int rc = p.wait(300s);
  out = p.out() + p.err();
  return rc;
}

double trial_value(const std::string& folder, const std::string& column) {
  const trace::CsvTable t = trace::read_csv(folder + "/trials.csv");
  const std::string& text = t.rows.at(0)[t.column(column)];
  return text.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(text);
}

// The hardware workflow on the virtual UR5e standing in for the robot: run folder, metrics,
// replay, the simulated twin, a replay sweep that compare reads.
TEST(RobotRun, FolderMetricsReplayTwinAndReplaySweep) {
  const std::string dir = test::fresh_dir("robot_run");
  const json config = e2e_config();
  const std::string run = record_run(dir, config, config);
  ASSERT_FALSE(run.empty());

  // The folder the runner wrote.
  const json manifest = config::read_json_file(run + "/manifest.json");
  EXPECT_EQ(manifest.at("kind"), "robot");
  EXPECT_EQ(manifest.at("controller_version"), "5.15.0 build 0");
  EXPECT_FALSE(manifest.at("runner_version").get<std::string>().empty());
  EXPECT_EQ(manifest.at("robot_host"), "127.0.0.1");
  EXPECT_EQ(manifest.at("stop_reason"), "done");
  EXPECT_EQ(manifest.at("completed"), true);
  EXPECT_TRUE(std::regex_match(manifest.at("start_time").get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")));
  const json stored = config::read_json_file(run + "/config.json");
  EXPECT_EQ(manifest.at("config_hash"), trace::config_hash(stored));
  EXPECT_EQ(stored.at("scene"), config.at("scene"));
  const trace::CsvTable t = test::expect_intact_trace(run + "/trace.csv", 20.0, false);
  const trace::CsvTable timings = trace::read_csv(run + "/timings.csv");
  EXPECT_EQ(timings.rows.size(), t.rows.size());
  EXPECT_EQ(timings.rows.back()[timings.column("cycle")], std::to_string(t.rows.size()));

  // metrics completes it; the verdict is the one observed.
  std::string out;
  ASSERT_EQ(wabench(dir, {"metrics", run, "--observed", "0=balanced"}, out), 0) << out;
  EXPECT_TRUE(std::filesystem::exists(run + "/summary.json"));
  EXPECT_EQ(trial_value(run, "balanced"), 1.0);
  EXPECT_EQ(config::read_json_file(run + "/manifest.json").at("observed").at("0"), "balanced");

  // The replay reproduces every recorded command and estimate.
  ASSERT_EQ(wabench(dir, {"replay", run}, out), 0) << out;
  EXPECT_NE(out.find("reproduced bit for bit"), std::string::npos) << out;

  // wabench run of the same seed, the round trip modelled: the metrics agree.
  json sim = config;
  sim["trial"]["command_latency_cycles"] = command_latency_from_trace(run + "/trace.csv");
  write_json(dir + "/sim.json", sim);
  ASSERT_EQ(wabench(dir, {"run", dir + "/sim.json", "--out", dir + "/sim"}, out), 0) << out;
  for (const char* m : {"correction_command_error_m", "com_error_x_m", "com_error_y_m"}) {
    const double a = trial_value(run, m), b = trial_value(dir + "/sim", m);
    std::printf("%s: robot run %.4f mm, wabench run %.4f mm\n", m, 1e3 * a, 1e3 * b);
    // Measured 0.02-0.07 mm: the scene's truth knows the block where it was put, the
    // simulation's where the closing pads pushed it.
    EXPECT_NEAR(a, b, 1e-4) << m;
  }
  EXPECT_NEAR(trial_value(run, "mass_error_kg"), trial_value(dir + "/sim", "mass_error_kg"), 1e-3);

  // The twin passes every row.
  const int twin_rc = wabench(dir, {"twin", run}, out);
  EXPECT_EQ(twin_rc, 0) << out;
  EXPECT_EQ(config::read_json_file(run + "/twin/twin.json").at("passed"), twin_rc == 0);

  // A variant: the paper's plain least squares on the same recorded data.
  ASSERT_EQ(wabench(dir,
                    {"replay", run, "--set", "controller.com.remove_force_drift=false", "--out",
                     dir + "/variant"},
                    out),
            0)
      << out;
  EXPECT_NE(out.find("variant open loop from cycle"), std::string::npos) << out;
  EXPECT_EQ(config::read_json_file(dir + "/variant/manifest.json").at("open_loop"), true);
  EXPECT_NE(trial_value(dir + "/variant", "com_error_x_m"), trial_value(run, "com_error_x_m"));

  // A replay sweep over that parameter and a simulated sweep over it: compare reads both.
  const json axes = json::array(
      {{{"path", "controller.com.remove_force_drift"}, {"values", json::array({true, false})}}});
  write_json(dir + "/replay_sweep.json", {{"replay_runs", json::array({"run"})}, {"axes", axes}});
  ASSERT_EQ(wabench(dir, {"sweep", dir + "/replay_sweep.json", "--out", dir + "/replays"}, out), 0)
      << out;
  write_json(dir + "/sim_sweep.json", {{"base", config}, {"axes", axes}, {"trials_per_cell", 1}});
  ASSERT_EQ(wabench(dir, {"sweep", dir + "/sim_sweep.json", "--out", dir + "/sims"}, out), 0)
      << out;
  ASSERT_EQ(wabench(dir, {"compare", dir + "/replays", dir + "/sims"}, out), 0) << out;
  EXPECT_NE(out.find(R"(cell {"controller.com.remove_force_drift":false})"), std::string::npos)
      << out;
  EXPECT_NE(out.find(R"(cell {"controller.com.remove_force_drift":true})"), std::string::npos)
      << out;
}

// A dry run is a folder of its own kind, which the twin refuses (the arm stood still).
TEST(RobotRun, DryRunFolder) {
  const std::string dir = test::fresh_dir("robot_dry_run");
  write_json(dir + "/serve.json", e2e_config());
  test::Process serve(serve_args(dir + "/serve.json", {}), dir + "/serve.err");
  const Ports ports = start_serve(serve);
  ASSERT_FALSE(ports.rtde.empty());
  test::Process runner(runner_args(dir + "/serve.json", ports,
                                   {"--dry-run", "--max-duration", "1", "--out", dir + "/dry"}),
                       dir + "/runner.err");
  EXPECT_EQ(runner.wait(60s), 0) << runner.err();
  serve.signal(SIGTERM);
  EXPECT_EQ(serve.wait(10s), 0) << serve.err();
  const json manifest = config::read_json_file(dir + "/dry/manifest.json");
  EXPECT_EQ(manifest.at("kind"), "robot-dry-run");
  EXPECT_EQ(manifest.at("stop_message"), "max_duration_s reached");
  // The folder's program is the one the virtual UR5e received, byte for byte, and the one
  // --print-program renders without a robot.
  const std::string program = file_text(dir + "/dry/program.script");
  EXPECT_EQ(manifest.at("program_sha256"), trace::sha256_hex(program));
  EXPECT_NE(serve.err().find("sha256 " + manifest.at("program_sha256").get<std::string>() + ")"),
            std::string::npos)
      << serve.err();
  test::Process printer(runner_args(dir + "/serve.json", ports,
                                    {"--print-program", "--out", dir + "/printed.script"}),
                        dir + "/printer.err");
  EXPECT_EQ(printer.wait(30s), 0) << printer.err();
  EXPECT_EQ(file_text(dir + "/printed.script"), program);
  test::expect_intact_trace(dir + "/dry/trace.csv", 1.0, false);
  std::string out;
  EXPECT_EQ(wabench(dir, {"twin", dir + "/dry"}, out), 2) << out;
  EXPECT_NE(out.find("is a dry run"), std::string::npos) << out;
  ASSERT_EQ(wabench(dir, {"metrics", dir + "/dry"}, out), 0) << out;
  EXPECT_EQ(trace::read_csv(dir + "/dry/trials.csv").rows.at(0).at(4), "timeout") << out;
}

// The tool identification as a runner mode: over RTDE against the virtual UR5e (the URDF's
// gripper: 1.1 kg, CoM 72.7 mm along the flange's z; the ur5e sensor preset), tool.json in the
// run folder. Measured: 1.1001 kg (std 2.0 g), CoM z 72.68 mm (std 0.18 mm).
TEST(RobotRun, ToolIdentificationFindsTheServedGripper) {
  const std::string dir = test::fresh_dir("tool_identification");
  json config = e2e_config();
  config["sensor"] = {{"preset", "ur5e"}};
  const std::string run = record_run(dir, config, config, {"--identify-tool"});
  ASSERT_FALSE(run.empty());
  const json manifest = config::read_json_file(run + "/manifest.json");
  EXPECT_EQ(manifest.at("task"), "identify_tool");
  EXPECT_EQ(manifest.at("stop_reason"), "done");
  const json tool = config::read_json_file(run + "/tool.json");
  const json& t = tool.at("controller").at("tool");
  const json& id = tool.at("identified");
  const double mass = t.at("mass_kg").get<double>();
  const double mass_std = id.at("mass_std_kg").get<double>();
  EXPECT_LT(std::abs(mass - 1.1), std::max(4.0 * mass_std, 0.002)) << tool.dump(2);
  const double truth[3] = {0.0, 0.0, 0.08 / 1.1};
  for (std::size_t i = 0; i < 3; ++i) {
    const double c = t.at("com_sensor_m").at(i).get<double>();
    const double sd = id.at("com_std_sensor_m").at(i).get<double>();
    EXPECT_LT(std::abs(c - truth[i]), std::max(4.0 * sd, 0.2e-3)) << i << " " << tool.dump(2);
  }
  // No task to measure, replay or twin.
  std::string out;
  EXPECT_EQ(wabench(dir, {"metrics", run}, out), 2) << out;
  EXPECT_NE(out.find("is no pick-and-place task"), std::string::npos) << out;
}

// The twin fails, naming the row, when the robot's payload is not the one the config describes.
TEST(RobotRun, TwinFailsWhenThePayloadDiffersFromTheScene) {
  struct Case {
    const char* name;
    const char* key;
    json served;
    const char* failed_row;
  };
  for (const Case& c : {Case{"heavier", "mass_kg", 1.2, "mass estimate"},
                        Case{"com_off", "com_offset_block_m", json::array({-0.065, 0.0, 0.0}),
                             "CoM estimate r_x"}}) {
    SCOPED_TRACE(c.name);
    const std::string dir = test::fresh_dir(std::string("twin_") + c.name);
    const json config = e2e_config();
    json served = config;
    served["scene"]["payload"][c.key] = c.served;
    const std::string run = record_run(dir, served, config);
    ASSERT_FALSE(run.empty());
    std::string out;
    EXPECT_EQ(wabench(dir, {"twin", run}, out), 1) << out;
    const std::regex failed(std::string(c.failed_row) + R"( +\S+ +\S+ +\S+ +\S+ +\S+ +FAIL)");
    EXPECT_TRUE(std::regex_search(out, failed)) << out;
    EXPECT_EQ(config::read_json_file(run + "/twin/twin.json").at("passed"), false);
  }
}

struct SetupFault {
  const char* name;
  std::vector<std::string> serve_option;
  const char* runner_message;
};

TEST(RunnerEndToEnd, SetupFaultsExitNonZeroBeforeAnythingIsCommanded) {
  const std::vector<SetupFault> faults = {
      {"not_found", {"--not-found", "ft_raw_wrench"}, "NOT_FOUND"},
      {"in_use", {"--in-use", "input_int_register_24"}, "IN_USE"},
      {"refused_start", {"--refuse-start"}, "refused CONTROL_PACKAGE_START"},
      // A controller older than 5.9 has no ft_raw_wrench: refused before any setup request.
      {"old_controller",
       {"--controller-version", "5.8.2"},
       "controller software 5.8.2 build 0 has no RTDE field ft_raw_wrench (from 5.9 on)"}};
  for (const SetupFault& f : faults) {
    SCOPED_TRACE(f.name);
    const std::string dir = test::fresh_dir(std::string("setup_") + f.name);
    write_json(dir + "/serve.json", e2e_config());
    test::Process serve(serve_args(dir + "/serve.json", f.serve_option), dir + "/serve.err");
    const Ports ports = start_serve(serve);
    ASSERT_FALSE(ports.rtde.empty());
    test::Process runner(runner_args(dir + "/serve.json", ports), dir + "/runner.err");
    EXPECT_EQ(runner.wait(30s), 3) << runner.err();
    EXPECT_NE(runner.err().find(f.runner_message), std::string::npos) << runner.err();
    serve.signal(SIGTERM);
    EXPECT_EQ(serve.wait(10s), 0) << serve.err();
    // Nothing reached the robot: no input package, no program.
    EXPECT_NE(serve.out().find(" 0 input packages; programs: 0 started, 0 refused"),
              std::string::npos)
        << serve.out();
  }
}

}  // namespace
}  // namespace wabench::harness
