// The runner (Ur5eRunner, the library of ur5e_rtde_runner) against the Bullet simulation served
// in real time by the virtual UR5e over loopback, with the default runner.safety policy. Every
// fault is injected from the server's cycle observer in the first cycle after the approach's
// speed peak (above 0.3 m/s, slowing down, the runner commanding speedl), so "while moving"
// holds, the speed at the fault bounds the speed at the stop, and cycles are the robot's, not wall
// time. For each: the stop
// reaches the robot's registers within 2 cycles of the runner's detection, the arm is below
// 1 mm/s within v / a + 3 cycles of the stop, the log says why, and the trace file is intact up
// to the detection. Setup faults throw before the runner sends a single input package.

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "e2e_support.hpp"
#include "harness/trial/trial_config.hpp"
#include "harness/virtual_robot/bullet_backend.hpp"
#include "robot/rtde/error.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/runner/runner.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using runner::RobotMode;
using runner::StopReason;

constexpr double kDt = 0.002;
constexpr double kMovingSpeed_m_per_s = 0.3;
constexpr double kStill_m_per_s = 0.001;

// Log lines of the runner, from its thread.
class Lines {
 public:
  void add(const std::string& line) {
    const std::lock_guard<std::mutex> lock(mutex_);
    lines_.push_back(line);
  }
  bool contains(const std::string& text) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : lines_)
      if (l.find(text) != std::string::npos) return true;
    return false;
  }
  std::string all() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::string s;
    for (const auto& l : lines_) s += l + "\n";
    return s;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

// The representative trial (ideal sensor) in a Bullet backend behind a running server; an
// optional fault fired from the cycle thread once the arm moves. `end_stats`, if given, gets the
// server's counters once it has stopped: every Rig has its own server, so they cover this
// attempt alone. Members build in order.
class Rig {
 public:
  using Fault = std::function<void(Rig&)>;

  explicit Rig(Fault fault = {}, ServerStats* end_stats = nullptr)
      : config_(trial_from(test::virtual_ur5e_config())),
        backend_(config_),
        fault_(std::move(fault)),
        end_stats_(end_stats) {
    VirtualUr5eOptions options;
    options.log = [this](const std::string& line) { server_log.add(line); };
    options.on_cycle = [this](const CycleRecord& r) { observe(r); };
    server_ = std::make_unique<VirtualUr5eServer>(backend_, options);
    server_ptr_.store(server_.get());
  }
  ~Rig() {
    server_ptr_.store(nullptr);
    server_->stop();
    if (end_stats_ != nullptr) *end_stats_ = server_->stats();
  }

  VirtualUr5eServer& server() { return *server_; }

  // The config's runner section with the default policy, watchdog and stale limit (the config
  // loosens them for desktops; these tests are about what a real robot runs with).
  runner::RunnerParams runner_params() const {
    runner::RunnerParams p = runner::runner_params_from_json(config_.runner);
    const runner::RunnerParams defaults;
    p.safety.max_missed_packages = defaults.safety.max_missed_packages;
    p.safety.package_timeout_s = defaults.safety.package_timeout_s;
    p.watchdog_hz = defaults.watchdog_hz;
    p.stale_cycles = defaults.stale_cycles;
    p.rtde_port = server_->rtde_port();
    p.script_port = server_->script_port();
    return p;
  }

  // Runs the runner to its end (30 s at most) writing `trace`; the result, or the exception's
  // text in `error`.
  runner::RunResult run(const std::string& trace, std::string* error = nullptr,
                        std::function<void(const runner::CycleTiming&)> on_cycle = {},
                        std::size_t trace_buffer_rows = runner::RunnerOptions{}.trace_buffer_rows) {
    runner::RunnerOptions options;
    options.trace_path = trace;
    options.on_cycle = std::move(on_cycle);
    options.trace_buffer_rows = trace_buffer_rows;
    runner::Ur5eRunner r(config_.controller, runner_params(), options);
    r.set_log([this](const std::string& line) { runner_log.add(line); });
    runner_.store(&r);
    auto done = std::async(std::launch::async, [&r, error]() {
      try {
        return r.run();
      } catch (const std::exception& e) {
        if (error != nullptr) *error = e.what();
        return runner::RunResult{};
      }
    });
    if (done.wait_for(30s) != std::future_status::ready) {
      ADD_FAILURE() << "the runner did not end within 30 s";
      r.request_stop();
    }
    runner::RunResult result = done.get();
    runner_.store(nullptr);
    return result;
  }

  // Asks the running runner to stop as SIGINT would (from the cycle thread).
  void signal_runner() {
    if (runner::Ur5eRunner* r = runner_.load()) r->request_stop();
  }

  std::vector<test::CycleSample> samples() const { return recorder_.samples(); }
  long long fault_cycle() const { return fault_cycle_.load(); }
  double fault_speed() const { return fault_speed_.load(); }
  double stop_decel() const { return runner_params().safety.stop_decel_m_per_s2; }

  Lines runner_log;
  Lines server_log;

 private:
  static TrialConfig trial_from(nlohmann::json j) {
    j["sensor"] = {{"preset", "ideal"}};
    return trial_config_from_json(j);
  }

  void observe(const CycleRecord& r) {
    recorder_.add(r);
    VirtualUr5eServer* s = server_ptr_.load();
    if (!fault_ || s == nullptr || fault_cycle_.load() >= 0) return;
    const double speed = r.snapshot->actual_tcp_speed_base.head<3>().norm();
    const double previous = std::exchange(previous_speed_, speed);
    // Moving under the runner's speedl (not already stopping for a reason of its own).
    const bool speedl = r.inputs->values.int_registers[runner::kModeRegister] ==
                        static_cast<std::int32_t>(RobotMode::kSpeedl);
    if (r.program == ProgramStatus::kRunning && speedl && speed > kMovingSpeed_m_per_s &&
        speed < previous) {
      fault_speed_.store(speed);
      fault_cycle_.store(r.cycle);
      fault_(*this);
    }
  }

  TrialConfig config_;
  BulletBackend backend_;
  Fault fault_;
  ServerStats* end_stats_;
  test::CycleRecorder recorder_;
  std::atomic<long long> fault_cycle_{-1};
  std::atomic<double> fault_speed_{0.0};
  double previous_speed_ = 0.0;  // cycle thread only
  std::atomic<VirtualUr5eServer*> server_ptr_{nullptr};
  std::atomic<runner::Ur5eRunner*> runner_{nullptr};
  std::unique_ptr<VirtualUr5eServer> server_;
};

// Retry policy. The moving scenarios run in real time on a shared machine, where a host stall of
// a few ms can stop the runner on its own missed-package policy before or during the fault.
// - Setup faults (RunnerSetupFaults.*) run once: nothing in them is timed.
// - A moving scenario that fails runs again (3 attempts at most) only if the host stalled in
//   that attempt for kStallMs (6 ms, 3 control periods) or more: the latest a virtual-robot
//   cycle ended past its slot (ServerStats::max_late_ms, the attempt's own server), or the
//   latest a StallProbe thread that wakes every 1 ms woke (a stall that spares the cycle
//   thread: the runner's thread or a server session not scheduled). A shorter stall costs at
//   most 2 packages in a row, which the runner's default policy tolerates, so a failure after
//   it is a defect and fails at once. Measured over 20 quiet runs of the 9 moving scenarios
//   (180 attempts, this machine, nothing else running): latest cycle 0 ms late at the median,
//   1.7 ms at p95, 2.9 ms at most; probe 1.3 / 3.6 / 5.0 ms; none reached 6 ms. (The old
//   conditions, a cycle 2 ms late or the probe 3 ms late, held in 25 of the 180.)
// - Each retry goes to stderr with the failed attempt's messages and overruns. A pass after a
//   retry ends with a "RETRIED ... passed" line, a CTest measurement "retries" and CTest details
//   (Test.xml, for a dashboard). CTest keeps a passing test's output in
//   Testing/Temporary/LastTest.log, prints it with -V and writes it to --output-junit files;
//   --output-on-failure alone shows it only for a failure.
// Wakes every millisecond and records how late it woke: a wake-up 3 ms or more late means the
// host did not schedule this process's threads (the runner's, the server's sessions) for that
// long, a stall the server's cycle counters cannot see when it spares the cycle thread.
class StallProbe {
 public:
  StallProbe()
      : thread_([this] {
          auto next = std::chrono::steady_clock::now();
          while (!stop_.load()) {
            next += 1ms;
            std::this_thread::sleep_until(next);
            const auto late = std::chrono::steady_clock::now() - next;
            const double late_ms = std::chrono::duration<double, std::milli>(late).count();
            if (late_ms > max_late_ms_.load()) max_late_ms_.store(late_ms);
            if (late > 1ms) next = std::chrono::steady_clock::now();  // no catch-up burst
          }
        }) {}
  ~StallProbe() {
    stop_.store(true);
    thread_.join();
  }
  double max_late_ms() const { return max_late_ms_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<double> max_late_ms_{0.0};
  std::thread thread_;
};

struct AttemptFailure {
  std::string where;  // file:line
  std::string message;
};

// A stall of 3 control periods: the default policy tolerates 2 missed packages in a row, so
// a shorter one cannot stop the runner on its own.
constexpr double kStallMs = 6.0;

template <typename Scenario>
void with_retries(Scenario scenario) {
  constexpr int kAttempts = 3;
  const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (int attempt = 1;; ++attempt) {
    ServerStats end;
    testing::TestPartResultArray results;
    double probe_late_ms = 0.0;
    {
      const StallProbe probe;
      const testing::ScopedFakeTestPartResultReporter reporter(
          testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
      scenario(end);
      probe_late_ms = probe.max_late_ms();
    }
    std::vector<AttemptFailure> failures;
    for (int i = 0; i < results.size(); ++i) {
      const testing::TestPartResult& r = results.GetTestPartResult(i);
      if (!r.failed()) continue;
      const std::string file = r.file_name() != nullptr ? r.file_name() : "?";
      failures.push_back({file + ":" + std::to_string(r.line_number()), r.message()});
    }
    std::printf(
        "%s attempt %d: %lld overruns (%lld slots skipped) in %lld cycles, latest cycle %.1f ms "
        "late, stall probe %.1f ms late at most, %zu failures\n",
        name.c_str(), attempt, end.overruns, end.skipped_periods, end.cycles, end.max_late_ms,
        probe_late_ms, failures.size());
    std::fflush(stdout);  // before the stderr lines below, in ctest's log
    if (failures.empty()) {
      if (attempt > 1) {
        testing::Test::RecordProperty("retries", attempt - 1);
        std::fprintf(stderr,
                     "RETRIED %s: passed on attempt %d of %d\n"
                     "<CTestMeasurement type=\"numeric/double\" name=\"retries\">%d"
                     "</CTestMeasurement>\n<CTestDetails>passed after %d retries</CTestDetails>\n",
                     name.c_str(), attempt, kAttempts, attempt - 1, attempt - 1);
      }
      return;
    }
    // A stall long enough to cost the runner more packages than its policy tolerates.
    const bool stalled = end.max_late_ms >= kStallMs || probe_late_ms >= kStallMs;
    if (!stalled || attempt == kAttempts) {
      if (!stalled) {
        std::fprintf(stderr,
                     "%s: attempt %d failed without a stall of the host (latest cycle %.1f ms "
                     "late, stall probe %.1f ms late, both below %.0f ms): not retried\n",
                     name.c_str(), attempt, end.max_late_ms, probe_late_ms, kStallMs);
      }
      for (const AttemptFailure& f : failures) ADD_FAILURE() << f.where << ": " << f.message;
      return;
    }
    std::fprintf(stderr,
                 "RETRIED %s: attempt %d of %d failed after a stall of the host (latest cycle "
                 "%.1f ms late, stall probe %.1f ms late); its failures:\n",
                 name.c_str(), attempt, kAttempts, end.max_late_ms, probe_late_ms);
    for (const AttemptFailure& f : failures)
      std::fprintf(stderr, "  %s: %s\n", f.where.c_str(), f.message.c_str());
    std::fflush(stderr);
  }
}

// Cycles to decelerate from v at a, plus 3: detection, the command's trip, one cycle of slack.
long stop_bound_cycles(double v, double a) {
  return static_cast<long>(std::ceil(v / a / kDt)) + 3;
}

// The checks shared by the faults the runner detects: stop in the registers within 2 cycles of
// the detection, arm still within v / a + 3 cycles of the stop, trace intact to the detection.
void expect_stopped_in_time(Rig& rig, const runner::RunResult& result, const std::string& trace,
                            bool gap_in_trace) {
  const auto s = rig.samples();
  ASSERT_GE(rig.fault_cycle(), 0) << "the arm never moved faster than 0.3 m/s: " << result.message;
  ASSERT_GE(result.stop_timestamp_s, 0.0);
  const long long detect_cycle = std::llround(result.stop_timestamp_s / kDt);
  // A detection between packages (signal, overdue) carries the last package's timestamp.
  EXPECT_GE(detect_cycle, rig.fault_cycle() - 1) << "stopped before the fault";
  const long fault = test::index_of_cycle(s, rig.fault_cycle());
  ASSERT_GE(fault, 0);
  const long stop = test::first_from(s, fault, [](const test::CycleSample& c) {
    return c.mode == static_cast<std::int32_t>(RobotMode::kStop);
  });
  ASSERT_GE(stop, 0) << "no stop command reached the robot";
  ASSERT_GT(s[static_cast<std::size_t>(stop)].cycle, rig.fault_cycle())
      << "the stop command came before the fault";
  EXPECT_LE(s[static_cast<std::size_t>(stop)].cycle - detect_cycle, 2)
      << "stop command reached the robot " << s[static_cast<std::size_t>(stop)].cycle - detect_cycle
      << " cycles after the runner detected the fault";
  const long still = test::first_from(
      s, stop, [](const test::CycleSample& c) { return c.speed_m_per_s < kStill_m_per_s; });
  ASSERT_GE(still, 0) << "the arm never came to rest";
  const long bound = stop_bound_cycles(rig.fault_speed(), rig.stop_decel());
  EXPECT_LE(still - stop, bound) << "v " << rig.fault_speed() << " m/s, a " << rig.stop_decel();
  std::printf(
      "fault at cycle %lld (%.3f m/s), detected %lld, stop at the robot +%lld cycles, "
      "arm still after %ld cycles (bound %ld)\n",
      rig.fault_cycle(), rig.fault_speed(), detect_cycle,
      s[static_cast<std::size_t>(stop)].cycle - detect_cycle, still - stop, bound);
  EXPECT_TRUE(result.arm_still);
  test::expect_intact_trace(trace, result.stop_timestamp_s, gap_in_trace);
}

// The runner's own stop came first: the robot program's watchdog never fired.
void expect_watchdog_quiet(Rig& rig) {
  for (const test::CycleSample& c : rig.samples())
    ASSERT_NE(c.program, ProgramStatus::kWatchdogStopped)
        << "the watchdog stopped the program at cycle " << c.cycle << ", before the runner";
}

TEST(RunnerFaults, ProtectiveStopWhileMoving) {
  with_retries([](ServerStats& end) {
    Rig rig([](Rig& r) { r.server().protective_stop(); }, &end);
    const std::string trace = test::fresh_dir("pstop") + "/trace.csv";
    const runner::RunResult r = rig.run(trace);
    EXPECT_EQ(r.reason, StopReason::kSafetyMode) << r.message << "\n" << rig.runner_log.all();
    EXPECT_TRUE(rig.runner_log.contains(
        "stopping (safety_mode): the robot reports safety_mode 3 (protective stop)"))
        << rig.runner_log.all();
    expect_stopped_in_time(rig, r, trace, false);
    // The robot brakes on its own at the protective-stop deceleration from the fault's cycle on.
    const auto s = rig.samples();
    const long fault = test::index_of_cycle(s, rig.fault_cycle());
    const long pstop = test::first_from(s, fault, [](const auto& c) { return c.protective_stop; });
    ASSERT_GE(pstop, 0);
    EXPECT_LE(pstop - fault, 1);
    const long still =
        test::first_from(s, pstop, [](const auto& c) { return c.speed_m_per_s < kStill_m_per_s; });
    ASSERT_GE(still, 0);
    EXPECT_LE(
        still - pstop,
        stop_bound_cycles(rig.fault_speed(), VirtualUr5eOptions{}.protective_stop_decel_m_per_s2));
  });
}

TEST(RunnerFaults, DroppedPackagesBeyondThePolicyWhileMoving) {
  with_retries([](ServerStats& end) {
    // Default policy: 2 missing packages in a row are tolerated, the third stops.
    Rig rig([](Rig& r) { r.server().drop_next_packages(10); }, &end);
    const std::string trace = test::fresh_dir("drop") + "/trace.csv";
    const runner::RunResult r = rig.run(trace);
    EXPECT_EQ(r.reason, StopReason::kMissedDeadline) << r.message << "\n" << rig.runner_log.all();
    EXPECT_TRUE(rig.runner_log.contains("packages missing in a row"));
    EXPECT_TRUE(rig.runner_log.contains("runner.safety.max_missed_packages = 2"));
    expect_stopped_in_time(rig, r, trace, true);
    expect_watchdog_quiet(rig);
  });
}

TEST(RunnerFaults, TwoDroppedPackagesAreTolerated) {
  with_retries([](ServerStats& end) {
    // Two packages lost, then the run goes on; 0.2 s later a signal ends it (not the policy).
    Rig rig([](Rig& r) { r.server().drop_next_packages(2); }, &end);
    const std::string trace = test::fresh_dir("drop2") + "/trace.csv";
    std::atomic<bool> finished{false};
    std::thread stopper([&rig, &finished] {
      rig.server().wait_until(
          [&](const ServerStats& st) {
            return finished.load() ||
                   (rig.fault_cycle() >= 0 && st.cycles > rig.fault_cycle() + 100);
          },
          20s);
      rig.signal_runner();
    });
    const runner::RunResult r = rig.run(trace);
    finished.store(true);
    stopper.join();
    EXPECT_EQ(r.reason, StopReason::kSignal) << r.message << "\n" << rig.runner_log.all();
    EXPECT_GE(rig.fault_cycle(), 0);
    test::expect_intact_trace(trace, r.stop_timestamp_s, true);
  });
}

TEST(RunnerFaults, LatePackagesWhileMoving) {
  with_retries([](ServerStats& end) {
    // One package held 30 ms (those behind it wait too): overdue 4, 6, 8 ms after the last one.
    Rig rig([](Rig& r) { r.server().delay_next_packages(30ms, 1); }, &end);
    const std::string trace = test::fresh_dir("late") + "/trace.csv";
    const runner::RunResult r = rig.run(trace);
    EXPECT_EQ(r.reason, StopReason::kMissedDeadline) << r.message << "\n" << rig.runner_log.all();
    EXPECT_TRUE(rig.runner_log.contains("(overdue)")) << rig.runner_log.all();
    expect_stopped_in_time(rig, r, trace, false);
    expect_watchdog_quiet(rig);
    EXPECT_GE(r.resent_commands, 2) << "overdue packages should resend the last command";
  });
}

TEST(RunnerFaults, AnExceptionInTheLoopWhileMovingStops) {
  with_retries([](ServerStats& end) {
    // The loop throws (here from its per-cycle hook) once the arm moves: the stop path runs.
    std::atomic<bool> throw_now{false};
    Rig rig([&throw_now](Rig&) { throw_now.store(true); }, &end);
    const std::string trace = test::fresh_dir("throw") + "/trace.csv";
    const runner::RunResult r = rig.run(trace, nullptr, [&throw_now](const runner::CycleTiming&) {
      if (throw_now.exchange(false)) throw std::runtime_error("injected failure");
    });
    EXPECT_EQ(r.reason, StopReason::kInternalError) << r.message << "\n" << rig.runner_log.all();
    EXPECT_TRUE(rig.runner_log.contains(
        "stopping (internal_error): unexpected error in the control loop: injected failure"))
        << rig.runner_log.all();
    expect_stopped_in_time(rig, r, trace, false);
  });
}

TEST(RunnerFaults, ATraceRingThatFillsStopsTheRunInsteadOfDroppingRows) {
  with_retries([](ServerStats& end) {
    // A ring of 2 rows against a writer that drains every 10 ms fills within a few cycles.
    Rig rig({}, &end);
    const std::string trace = test::fresh_dir("trace_full") + "/trace.csv";
    const runner::RunResult r = rig.run(trace, nullptr, {}, 2);
    EXPECT_EQ(r.reason, StopReason::kTrace) << r.message << "\n" << rig.runner_log.all();
    EXPECT_NE(r.message.find("its ring of 2 rows is full"), std::string::npos) << r.message;
    EXPECT_TRUE(r.arm_still);
    // Every row the ring took is on disk, whole.
    const trace::CsvTable t = trace::read_csv(trace);
    EXPECT_EQ(t.dropped_rows, 0);
    EXPECT_GE(t.rows.size(), 2u);
  });
}

TEST(RunnerFaults, AConnectionLostInTheFirstSecondsNamesTheBootRestart) {
  with_retries([](ServerStats& end) {
    Rig rig({}, &end);
    std::atomic<bool> finished{false};
    std::thread breaker([&rig, &finished] {
      // Half a second into the program, before the arm moves far.
      rig.server().wait_until(
          [&](const ServerStats& st) {
            return finished.load() || (st.program == ProgramStatus::kRunning && st.cycles > 400);
          },
          20s);
      rig.server().disconnect_clients();
    });
    const runner::RunResult r = rig.run(test::fresh_dir("early_disconnect") + "/trace.csv");
    finished.store(true);
    breaker.join();
    EXPECT_EQ(r.reason, StopReason::kDisconnected) << r.message;
    EXPECT_NE(r.message.find("restarts its RTDE server once"), std::string::npos) << r.message;
  });
}

TEST(RunnerFaults, SignalWhileMoving) {
  with_retries([](ServerStats& end) {
    Rig rig([](Rig& r) { r.signal_runner(); }, &end);
    const std::string trace = test::fresh_dir("signal") + "/trace.csv";
    const runner::RunResult r = rig.run(trace);
    EXPECT_EQ(r.reason, StopReason::kSignal) << r.message;
    EXPECT_TRUE(rig.runner_log.contains("stopping (signal)"));
    expect_stopped_in_time(rig, r, trace, false);
  });
}

TEST(RunnerFaults, DisconnectWhileMovingIsStoppedByTheRobotsWatchdog) {
  with_retries([](ServerStats& end) {
    Rig rig([](Rig& r) { r.server().disconnect_clients(); }, &end);
    const std::string trace = test::fresh_dir("disconnect") + "/trace.csv";
    const runner::RunResult r = rig.run(trace);
    EXPECT_EQ(r.reason, StopReason::kDisconnected) << r.message << "\n"
                                                   << rig.runner_log.all() << "server:\n"
                                                   << rig.server_log.all();
    EXPECT_TRUE(rig.runner_log.contains("connection to the robot lost"));
    EXPECT_TRUE(rig.runner_log.contains("watchdog"));
    ASSERT_TRUE(rig.server().wait_until(
        [](const ServerStats& st) { return st.program == ProgramStatus::kWatchdogStopped; }, 5s));
    ASSERT_TRUE(rig.server().wait_until(
        [&](const ServerStats& st) { return st.cycles > rig.fault_cycle() + 200; }, 5s));
    // Nothing can carry a stop: the robot program's watchdog (250 Hz: more than 2 quiet cycles)
    // is the detection, and it stops the arm in the same cycle.
    const auto s = rig.samples();
    const long fault = test::index_of_cycle(s, rig.fault_cycle());
    ASSERT_GE(fault, 0);
    const long stopped = test::first_from(s, fault, [](const test::CycleSample& c) {
      return c.program == ProgramStatus::kWatchdogStopped;
    });
    ASSERT_GE(stopped, 0);
    const long last_input = test::first_from(s, fault, [&](const test::CycleSample& c) {
      return c.counter == s[static_cast<std::size_t>(stopped)].counter;
    });
    // Last update in cycle U; quiet in U+1, U+2; the third quiet cycle (U+3) exceeds 4 ms.
    EXPECT_LE(stopped - last_input, 3) << "watchdog fired late";
    const long still = test::first_from(
        s, stopped, [](const test::CycleSample& c) { return c.speed_m_per_s < kStill_m_per_s; });
    ASSERT_GE(still, 0);
    EXPECT_LE(still - stopped, stop_bound_cycles(rig.fault_speed(), rig.stop_decel()));
    test::expect_intact_trace(trace, r.robot_time_s, false);
  });
}

// Setup faults: the runner throws naming the cause, and the robot saw no input package and no
// program (nothing was commanded).
void expect_setup_failure(Rig& rig, const std::string& expected_text) {
  std::string error;
  const std::string trace = test::fresh_dir("setup") + "/trace.csv";
  rig.run(trace, &error);
  EXPECT_NE(error.find(expected_text), std::string::npos) << error;
  const ServerStats st = rig.server().stats();
  EXPECT_EQ(st.inputs_received, 0);
  EXPECT_EQ(st.programs_started + st.programs_refused, 0);
  for (const auto& c : rig.samples()) ASSERT_LT(c.speed_m_per_s, 1e-6) << "cycle " << c.cycle;
}

// Run once each: nothing here is timed, so a failure is a defect (see the retry policy).
TEST(RunnerSetupFaults, NotFoundOutput) {
  Rig rig;
  rig.server().set_output_not_found("ft_raw_wrench");
  expect_setup_failure(rig, "ft_raw_wrench");
}

TEST(RunnerSetupFaults, InUseInput) {
  Rig rig;
  rig.server().set_input_in_use("input_double_register_24");
  expect_setup_failure(rig, "input_double_register_24");
}

TEST(RunnerSetupFaults, RefusedStart) {
  Rig rig;
  rig.server().set_refuse_start();
  expect_setup_failure(rig, "refused CONTROL_PACKAGE_START");
}

}  // namespace
}  // namespace wabench::harness
