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
#include <regex>
#include <string>
#include <vector>

#include "e2e_support.hpp"
#include "harness/trial/trial_config.hpp"
#include "process.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

const std::string kWabench = WABENCH_BIN_DIR "/wabench";
const std::string kRunner = WABENCH_BIN_DIR "/ur5e_rtde_runner";

void write_json(const std::string& path, const json& j) {
  std::ofstream(path) << j.dump(2) << "\n";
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
