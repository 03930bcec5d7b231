// bench_rtde_loop: the runner (Ur5eRunner, as in ur5e_rtde_runner, trace written as it goes)
// against the virtual UR5e (Bullet simulation, real time, 500 Hz) on loopback, for a given
// duration, the representative task started afresh whenever it ends. Reports, over every cycle:
// the period jitter of the robot's output packages (at the server) and of their arrival at the
// runner, the runner's compute time (controller step and safety) and whole cycle (receive to
// command sent, trace row included), the command round trip through the echo register, and the
// missed cycles. A measurement, not a test: nothing here passes or fails.
//
//   build/bin/bench_rtde_loop [--duration 60] [--config sweeps/virtual_ur5e.json] [--no-trace]
//                             [--realtime-priority P]

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "harness/trial/trial_config.hpp"
#include "harness/virtual_robot/bullet_backend.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/runner/runner.hpp"

namespace {

namespace hs = wabench::harness;
namespace rn = wabench::runner;
using Clock = std::chrono::steady_clock;

constexpr double kPeriod_us = 2000.0;

double us(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

struct Distribution {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double quantile(double q) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(std::llround(q * static_cast<double>(v.size() - 1)));
    return v[i];
  }
  void print(const char* name, const char* unit) {
    std::printf("  %-48s %9.1f %9.1f %9.1f  %s  (n = %zu)\n", name, quantile(0.5), quantile(0.99),
                quantile(1.0), unit, v.size());
  }
};

// What the runner's cycle callback sees, with the send times of the counters for the echo.
struct RunnerSide {
  Distribution period_jitter_us;  // |arrival interval - 2 ms|
  Distribution compute_us;        // arrived -> computed
  Distribution cycle_us;          // arrived -> sent
  Distribution round_trip_us;     // counter sent -> first package echoing it
  Distribution round_trip_cycles;
  long long missed = 0;  // packages the timestamps say never arrived
  long long cycles = 0;
  std::array<Clock::time_point, 4096> sent_at{};
  std::array<long, 4096> sent_cycle{};
  std::array<bool, 4096> sent_valid{};  // counters sent after a package (not stop repeats)
  std::int32_t last_echo = 0;
  Clock::time_point last_arrival{};
  bool have_last = false;

  void on_cycle(const rn::CycleTiming& t) {
    ++cycles;
    missed += t.gap_cycles - 1;
    if (have_last && t.gap_cycles == 1)
      period_jitter_us.add(std::abs(us(t.arrived - last_arrival) - kPeriod_us));
    last_arrival = t.arrived;
    have_last = true;
    compute_us.add(us(t.computed - t.arrived));
    cycle_us.add(us(t.sent - t.arrived));
    // The echo moved on: every counter up to it has made the round trip.
    for (std::int32_t c = last_echo + 1; last_echo > 0 && c <= t.echoed_counter; ++c) {
      const std::size_t slot = static_cast<std::size_t>(c) % sent_at.size();
      if (!sent_valid[slot]) continue;
      sent_valid[slot] = false;
      round_trip_us.add(us(t.arrived - sent_at[slot]));
      round_trip_cycles.add(static_cast<double>(t.cycle - sent_cycle[slot]));
    }
    if (t.echoed_counter > 0) last_echo = t.echoed_counter;
    const std::size_t slot = static_cast<std::size_t>(t.counter_sent) % sent_at.size();
    sent_at[slot] = t.sent;
    sent_cycle[slot] = t.cycle;
    sent_valid[slot] = true;
  }
  void new_run() {
    have_last = false;
    last_echo = 0;
    sent_valid.fill(false);
  }
};

// The server's publish times, from its cycle observer.
struct ServerSide {
  std::mutex mutex;
  Distribution period_jitter_us;
  Clock::time_point last{};
  long long last_cycle = -1;
  void on_cycle(const hs::CycleRecord& r) {
    const Clock::time_point now = Clock::now();
    const std::lock_guard<std::mutex> lock(mutex);
    if (last_cycle >= 0 && r.cycle == last_cycle + 1)
      period_jitter_us.add(std::abs(us(now - last) - kPeriod_us));
    last = now;
    last_cycle = r.cycle;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Timing of the runner against the virtual UR5e on loopback"};
  double duration_s = 60.0;
  std::string config_path = WABENCH_SOURCE_DIR "/sweeps/virtual_ur5e.json";
  bool no_trace = false;
  int priority = 0;
  app.add_option("--duration", duration_s, "wall time to measure [s]")->check(CLI::PositiveNumber);
  app.add_option("--config", config_path, "trial config with a runner section")
      ->check(CLI::ExistingFile);
  app.add_flag("--no-trace", no_trace, "do not write the runner's trace");
  app.add_option("--realtime-priority", priority,
                 "SCHED_FIFO priority for the server's and the runner's threads (0: off)")
      ->check(CLI::Range(0, 99));
  CLI11_PARSE(app, argc, argv);

  try {
    nlohmann::json j = wabench::config::read_json_file(config_path);
    const hs::TrialConfig config = hs::trial_config_from_json(j);
    rn::RunnerParams params = rn::runner_params_from_json(config.runner);
    const auto dir = std::filesystem::path(config_path).parent_path();
    if (!params.gripper.urcap_preamble_file.empty())
      params.gripper.urcap_preamble_file =
          (dir / params.gripper.urcap_preamble_file).lexically_normal().string();
    const std::string trace =
        no_trace ? ""
                 : (std::filesystem::temp_directory_path() / "bench_rtde_loop_trace.csv").string();

    RunnerSide runner_side;
    ServerSide server_side;
    std::map<std::string, int> stops;
    long long overruns = 0, skipped = 0, server_cycles = 0;
    int runs = 0;
    const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(duration_s));
    while (Clock::now() < end) {
      hs::BulletBackend backend(config);
      hs::VirtualUr5eOptions options;
      options.log = [](const std::string&) {};
      options.on_cycle = [&](const hs::CycleRecord& r) { server_side.on_cycle(r); };
      options.realtime_priority = priority;
      hs::VirtualUr5eServer server(backend, options);
      params.robot_host = "127.0.0.1";
      params.rtde_port = server.rtde_port();
      params.script_port = server.script_port();
      rn::RunnerOptions ro;
      ro.trace_path = trace;
      ro.max_duration_s = std::chrono::duration<double>(end - Clock::now()).count();
      ro.on_cycle = [&](const rn::CycleTiming& t) { runner_side.on_cycle(t); };
      ro.realtime_priority = priority;
      runner_side.new_run();
      rn::Ur5eRunner r(config.controller, params, ro);
      r.set_log([](const std::string& line) {
        if (line.rfind("warning", 0) == 0) std::fprintf(stderr, "%s\n", line.c_str());
      });
      const rn::RunResult result = r.run();
      ++stops[result.message.empty() ? rn::stop_reason_name(result.reason) : result.message];
      server.stop();
      const hs::ServerStats st = server.stats();
      overruns += st.overruns;
      skipped += st.skipped_periods;
      server_cycles += st.cycles;
      ++runs;
    }

    std::printf(
        "bench_rtde_loop: %.0f s, %d task run(s), %lld runner cycles, trace %s, %s\n", duration_s,
        runs, runner_side.cycles, trace.empty() ? "off" : trace.c_str(),
        priority > 0 ? ("SCHED_FIFO " + std::to_string(priority)).c_str() : "normal scheduling");
    std::printf("  %-48s %9s %9s %9s\n", "", "p50", "p99", "max");
    server_side.period_jitter_us.print("robot output period jitter |dt - 2 ms| (server)", "us");
    runner_side.period_jitter_us.print("package arrival period jitter (runner)", "us");
    runner_side.compute_us.print("controller compute (step + safety)", "us");
    runner_side.cycle_us.print("runner cycle (receive to command sent, trace)", "us");
    runner_side.round_trip_us.print("command round trip via echo register", "us");
    runner_side.round_trip_cycles.print("command round trip via echo register", "cycles");
    std::printf("  missed packages (timestamp gaps at the runner): %lld\n", runner_side.missed);
    std::printf("  server: %lld cycles, %lld overruns, %lld 2 ms slots skipped\n", server_cycles,
                overruns, skipped);
    for (const auto& [why, n] : stops) std::printf("  run ended %d x: %s\n", n, why.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
