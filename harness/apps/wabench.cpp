// wabench: runs the controller library against the Bullet simulation - one trial (run), Monte
// Carlo sweeps on all cores (sweep), shard merging (merge), comparing two runs (compare),
// throughput at several thread counts (bench), the virtual UR5e over RTDE (serve), the wrist
// sensor's noise and drift from a still stretch of a trace (sensor-noise), and recorded runs:
// their metrics (metrics), open-loop replay (replay) and simulated twin (twin).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <tuple>
#include <utility>

#include "harness/hardware/robot_run.hpp"
#include "harness/noise/sensor_noise.hpp"
#include "harness/results/stats.hpp"
#include "harness/sweep/compare.hpp"
#include "harness/sweep/sweep_runner.hpp"
#include "harness/sweep/sweep_spec.hpp"
#include "harness/trial/trial.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"
#include "wabench_serve.hpp"

namespace hs = wabench::harness;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kExitConfigError = 2;

// SIGTERM (what SLURM sends on preemption, requeue and time limit) and SIGINT stop a sweep
// between trials: the running trials finish and are written, the folder resumes with --resume,
// and wabench exits with 128 + the signal (143, 130), as a shell reports a process it ended.
// A second one ends it at once (a second Ctrl-C), like a kill: the rows written so far stay.
std::atomic<bool> g_stop_requested{false};
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void request_stop(int signal_number) {
  if (g_stop_requested.load()) {
    constexpr char kMessage[] =
        "wabench sweep: a second stop signal, ending now; the rows written so far are kept, "
        "continue with --resume\n";
    // Only async-signal-safe calls here: write, signal, raise.
    [[maybe_unused]] const auto written = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_stop_signal = signal_number;
  g_stop_requested.store(true);
}

void stop_on_signals() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  for (const int signal_number : {SIGTERM, SIGINT}) sigaction(signal_number, &action, nullptr);
}

// After a stopped sweep: what happened and how to go on; the exit code.
int report_stopped(const std::string& config_path, const std::string& out_dir,
                   const std::string& shard, int trials, long ran, long pending) {
  const int signal_number = g_stop_signal;
  std::string same = shard == "1/1" ? "" : " --shard " + shard;
  if (trials > 0) same += " --trials " + std::to_string(trials);
  std::fprintf(stderr,
               "wabench sweep: stopped by %s after %ld of the %ld trials left; every finished "
               "trial is in %s. Continue with: wabench sweep %s --out %s --resume%s\n",
               signal_number == SIGINT ? "SIGINT" : "SIGTERM", ran, pending, out_dir.c_str(),
               config_path.c_str(), out_dir.c_str(), same.c_str());
  return 128 + (signal_number == SIGINT ? SIGINT : SIGTERM);
}

// A planned trial's config, its seed the plan's.
hs::TrialConfig planned_config(const hs::TrialPlan& plan) {
  hs::TrialConfig config = hs::trial_config_from_json(plan.config);
  config.trial.seed = plan.seed;
  return config;
}

hs::TrialOutcome run_one(const hs::TrialPlan& plan, const std::string& trace_path,
                         int layer_columns) {
  const hs::TrialResult r = hs::run_trial(planned_config(plan), trace_path);
  hs::TrialOutcome o;
  o.status = r.status;
  o.metrics = hs::metric_values(r.metrics);
  const auto layers = hs::layer_metric_values(r.layers, layer_columns);
  o.metrics.insert(o.metrics.end(), layers.begin(), layers.end());
  o.sim_time_s = r.sim_time_s;
  o.physics_steps = r.physics_steps;
  return o;
}

// The largest placement.layers over the sweep's cells: the per-layer columns it needs.
int max_layers(const hs::SweepSpec& spec) {
  int layers = 1;
  for (long cell = 0; cell < spec.cell_count(); ++cell) {
    const json config = hs::plan_trial(spec, cell * spec.trials_per_cell).config;
    layers = std::max(layers, config.at("controller").at("placement").at("layers").get<int>());
  }
  return layers;
}

// The metric columns of a sweep (per-layer ones sized by its largest stack) and the trial
// function that fills them.
struct TrialRunner {
  std::vector<std::string> columns;
  hs::TrialFunction trial;
};
TrialRunner trial_runner(const hs::SweepSpec& spec) {
  const int layer_columns = max_layers(spec);
  TrialRunner r;
  r.columns = hs::metric_names();
  for (auto& name : hs::layer_metric_names(layer_columns)) r.columns.push_back(std::move(name));
  r.trial = [layer_columns](const hs::TrialPlan& plan, const std::string& trace) {
    return run_one(plan, trace, layer_columns);
  };
  return r;
}

std::string default_out(const std::string& config_path) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "results/" + fs::path(config_path).stem().string() + "_" + stamp;
}

// "K/N" with whole numbers 1 <= K <= N.
std::pair<int, int> parse_shard(const std::string& text) {
  int k = 0;
  int n = 0;
  const char* end = text.data() + text.size();
  const auto [after_k, ek] = std::from_chars(text.data(), end, k);
  bool ok = ek == std::errc() && after_k != end && *after_k == '/';
  if (ok) {
    const auto [after_n, en] = std::from_chars(after_k + 1, end, n);
    ok = en == std::errc() && after_n == end && k >= 1 && k <= n;
  }
  if (!ok)
    throw wabench::config::ConfigError("--shard '" + text +
                                       "': expected K/N with whole numbers 1 <= K <= N, e.g. 2/8");
  return {k, n};
}

// Sweeps over trial configs: the resolver plus the keys the resolved form leaves out.
hs::SweepTarget trial_sweep_target() {
  const auto& paths = hs::trial_config_paths();
  return {hs::resolve_trial_config, paths.presets, paths.refused, paths.missing_hints};
}

bool is_sweep(const json& j) {
  return j.contains("axes") || j.contains("base") || j.contains("base_file");
}

std::string fmt(const json& v, double scale) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v.get<double>() * scale);
  return buf;
}

// A compact table of the summary: per cell, its grid values and key metrics (mean [95 % CI]).
void print_summary(const std::string& dir) {
  const json s = wabench::config::read_json_file(dir + "/summary.json");
  struct Col {
    const char* metric;
    const char* label;
    double scale;
  };
  const Col cols[] = {{"correction_command_error_m", "corr_err_mm", 1e3},
                      {"release_com_to_line_m", "com_to_line_mm", 1e3},
                      {"com_error_norm_m", "com_err_mm", 1e3},
                      {"mass_error_kg", "mass_err_g", 1e3},
                      {"transport_sag_m", "sag_mm", 1e3},
                      {"balanced", "balanced", 1.0}};
  for (const auto& cell : s.at("cells")) {
    std::printf("cell %ld (n=%ld, ok %.0f %%):", cell.at("cell").get<long>(),
                cell.at("count").get<long>(), 100.0 * cell.at("ok_rate").get<double>());
    for (const auto& [k, v] : cell.at("axes").items())
      std::printf(" %s=%s", k.c_str(), v.dump().c_str());
    std::printf("\n");
    for (const auto& c : cols) {
      const auto& m = cell.at("metrics").at(c.metric);
      std::printf("    %-15s mean %9s  [%s, %s]  median %s  p95 %s\n", c.label,
                  fmt(m["mean"], c.scale).c_str(), fmt(m["ci95_low"], c.scale).c_str(),
                  fmt(m["ci95_high"], c.scale).c_str(), fmt(m["median"], c.scale).c_str(),
                  fmt(m["p95"], c.scale).c_str());
    }
  }
}

std::string num(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

int run_compare(const std::vector<std::string>& dirs, const std::vector<std::string>& metrics,
                const std::vector<std::string>& fail_if, double alpha, bool as_json) {
  const hs::Comparison c = hs::compare_runs(dirs.at(0), dirs.at(1), metrics);
  std::vector<hs::FailRule> rules;
  for (const auto& f : fail_if) rules.push_back(hs::parse_fail_rule(f));
  const auto regressions = hs::find_regressions(c, rules, alpha);
  if (as_json) {
    std::printf("%s\n", hs::to_json(c, regressions).dump(2).c_str());
  } else {
    std::printf("A = %s\nB = %s\n", c.dir_a.c_str(), c.dir_b.c_str());
    for (const auto& cell : c.cells) {
      std::printf("cell %s\n", cell.axes.dump().c_str());
      std::printf("  %-28s %5s %11s %5s %11s %11s %24s %9s\n", "metric", "n_A", "mean_A", "n_B",
                  "mean_B", "B-A", "95 % CI of B-A", "p");
      for (const auto& m : cell.metrics) {
        const std::string ci =
            m.welch.valid ? "[" + num(m.welch.ci95_low) + ", " + num(m.welch.ci95_high) + "]" : "-";
        std::printf("  %-28s %5d %11s %5d %11s %11s %24s %9s\n", m.metric.c_str(), m.a.count,
                    num(m.a.mean).c_str(), m.b.count, num(m.b.mean).c_str(),
                    num(m.b.mean - m.a.mean).c_str(), ci.c_str(),
                    m.welch.valid ? num(m.welch.p_value).c_str() : "-");
      }
    }
    for (const auto& axes : c.only_in_a) std::printf("only in A: cell %s\n", axes.dump().c_str());
    for (const auto& axes : c.only_in_b) std::printf("only in B: cell %s\n", axes.dump().c_str());
  }
  for (const auto& r : regressions) {
    std::fprintf(stderr, "regression: %s changed by %s (limit %s) in cell %s, p = %s\n",
                 r.rule.metric.c_str(), num(r.difference).c_str(), num(r.rule.delta).c_str(),
                 r.axes.dump().c_str(), num(r.p_value).c_str());
  }
  return regressions.empty() ? 0 : 1;
}

// Where a trial's time goes, per task phase: `trials` trials of the config (seeds from master
// seed 1) one after the other on this thread, each phase's wall time (controller, command,
// physics) and simulated time summed over them, and the settling after the task.
int run_phase_profile(const std::string& config_path, long trials) {
  const json config = wabench::config::read_json_file(config_path);
  if (is_sweep(config))
    throw wabench::config::ConfigError(config_path + ": expected a trial config");
  hs::SweepSpec spec;
  spec.base = hs::resolve_trial_config(config);
  spec.trials_per_cell = static_cast<int>(trials);
  std::array<double, wabench::controller::kPhaseCount> wall{}, sim{};
  double settle_wall = 0.0, settle_sim = 0.0;
  for (long k = 0; k < trials; ++k) {
    const hs::TrialConfig c = planned_config(hs::plan_trial(spec, k));
    const hs::TrialResult r = hs::run_trial(c);
    for (std::size_t p = 0; p < wall.size(); ++p) {
      wall[p] += r.phase_wall_s[p];
      sim[p] += static_cast<double>(r.phase_steps[p]) * c.controller.safety.nominal_period_s;
    }
    settle_wall += r.settle_wall_s;
    settle_sim += c.trial.settle_time_s;
  }
  double total = settle_wall, total_sim = settle_sim;
  for (std::size_t p = 0; p < wall.size(); ++p) {
    total += wall[p];
    total_sim += sim[p];
  }
  std::printf("%s, %ld trials, one thread: wall time per task phase\n", config_path.c_str(),
              trials);
  std::printf("  %-16s %10s %8s %14s %12s\n", "phase", "wall [s]", "share", "simulated [s]",
              "x realtime");
  const auto line = [&](const char* name, double w, double s_sim) {
    std::printf("  %-16s %10.3f %7.1f %% %14.2f %12.1f\n", name, w, 100.0 * w / total, s_sim,
                w > 0.0 ? s_sim / w : 0.0);
  };
  for (std::size_t p = 0; p < wall.size(); ++p)
    if (sim[p] > 0.0)
      line(wabench::controller::phase_name(static_cast<wabench::controller::Phase>(p)), wall[p],
           sim[p]);
  line("settling", settle_wall, settle_sim);
  line("total", total, total_sim);
  return 0;
}

// Trials per second of one trial config at each thread count: `repetitions` rounds of one run
// of `trials` trials per thread count (seeds from master seed 1), the order reversed every other
// round so slow drifts of a shared machine fall on both sides. The speed-up is the median of
// each round's own ratio to the first thread count. Each run is also split into the mean trial
// time and the share of the threads' time spent inside trials ("busy"): a speed-up short of the
// thread count with busy near 100 % is trials running slower side by side, not the runner.
//
// With `traced`, every run is followed (in reversed order every other round) by the same run with
// every trial writing its trace, and the traced run's cost is reported as the median of each
// round's own ratio of trial times.
int run_bench(const std::string& config_path, long trials, const std::vector<int>& thread_counts,
              int repetitions, bool traced) {
  json config = wabench::config::read_json_file(config_path);
  if (is_sweep(config))
    throw wabench::config::ConfigError(config_path + ": expected a trial config");
  hs::SweepSpec spec;
  spec.base = hs::resolve_trial_config(config);
  spec.trials_per_cell = static_cast<int>(trials);
  const json effective = {{"base", spec.base}, {"trials_per_cell", trials}};
  const TrialRunner runner = trial_runner(spec);
  const fs::path scratch =
      fs::temp_directory_path() / ("wabench_bench_" + std::to_string(::getpid()));
  const std::size_t n = thread_counts.size();
  std::vector<std::vector<double>> rates(n), trial_s(n), busy(n), speedups(n), trace_cost(n);
  double sim_s_per_trial = 0.0;
  hs::SweepSpec traced_spec = spec;
  for (long t = 0; t < trials; ++t) traced_spec.trace_trials.push_back(t);
  // One run: its report and the mean wall time of a trial in it.
  const auto one_run = [&](const hs::SweepSpec& s, int threads) {
    fs::remove_all(scratch);
    hs::SweepOptions options;
    options.out_dir = scratch.string();
    options.threads = threads;
    const auto report = hs::run_sweep(effective, s, runner.columns, runner.trial, options);
    double wall_in_trials = 0.0, sim = 0.0;
    for (const auto& row : wabench::trace::read_csv(scratch.string() + "/timings.csv").rows) {
      wall_in_trials += std::stod(row.at(1));
      sim += std::stod(row.at(2));
    }
    sim_s_per_trial = sim / static_cast<double>(report.ran);
    return std::make_pair(report, wall_in_trials / static_cast<double>(report.ran));
  };
  for (int rep = 0; rep < repetitions; ++rep) {
    std::vector<double> round(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = rep % 2 == 0 ? k : n - 1 - k;
      double traced_trial_s = 0.0;
      if (traced && rep % 2 == 1) traced_trial_s = one_run(traced_spec, thread_counts[i]).second;
      const auto [report, mean_trial_s] = one_run(spec, thread_counts[i]);
      if (traced && rep % 2 == 0) traced_trial_s = one_run(traced_spec, thread_counts[i]).second;
      if (traced) {
        trace_cost[i].push_back(traced_trial_s / mean_trial_s);
        std::printf("rep %d threads %d: traced trial %.3f s (%.2fx the untraced)\n", rep + 1,
                    thread_counts[i], traced_trial_s, traced_trial_s / mean_trial_s);
      }
      const double wall_in_trials = mean_trial_s * static_cast<double>(report.ran);
      const double busy_share = wall_in_trials / (thread_counts[i] * report.wall_s);
      round[i] = report.trials_per_s;
      rates[i].push_back(report.trials_per_s);
      trial_s[i].push_back(mean_trial_s);
      busy[i].push_back(busy_share);
      std::printf(
          "rep %d threads %d: %ld trials in %.2f s, %.3f trials/s, trial %.3f s, busy %.1f %%\n",
          rep + 1, thread_counts[i], report.ran, report.wall_s, report.trials_per_s, mean_trial_s,
          100.0 * busy_share);
    }
    for (std::size_t i = 0; i < n; ++i) speedups[i].push_back(round[i] / round[0]);
  }
  fs::remove_all(scratch);
  std::printf("%s, %ld trials per run, %d repetitions (medians; speed-up range over rounds):\n",
              config_path.c_str(), trials, repetitions);
  for (std::size_t i = 0; i < n; ++i) {
    const double median = hs::summarize(rates[i]).median;
    const auto speedup = hs::summarize(speedups[i]);
    std::printf(
        "  threads %d: %.3f trials/s (%.1fx real time per thread), trial %.3f s, busy %.1f %%, "
        "speed-up %.2fx [%.2f, %.2f], 1000 trials in %.0f s\n",
        thread_counts[i], median, median * sim_s_per_trial / static_cast<double>(thread_counts[i]),
        hs::summarize(trial_s[i]).median, 100.0 * hs::summarize(busy[i]).median, speedup.median,
        speedup.min, speedup.max, 1000.0 / median);
    if (traced)
      std::printf(
          "    traced: a trial writing its trace takes %.2fx an untraced one [%.2f, %.2f]\n",
          hs::summarize(trace_cost[i]).median, hs::summarize(trace_cost[i]).min,
          hs::summarize(trace_cost[i]).max);
  }
  return 0;
}

// The metrics of one trial, as a run folder's trials.csv holds them.
void print_trial(const std::string& label, const hs::TrialResult& r) {
  const auto& m = r.metrics;
  const auto mm = [](double v) { return num(1e3 * v); };
  std::printf(
      "%s: status %s, mass error %s g, CoM error (%s, %s) mm (std %s, %s), correction command "
      "error %s mm, execution error %s mm, release CoM to line %s mm, sag %s mm, balanced %s, "
      "slip detected %s\n",
      label.c_str(), r.status.c_str(), mm(m.mass_error_kg).c_str(), mm(m.com_error_x_m).c_str(),
      mm(m.com_error_y_m).c_str(), mm(m.com_std_x_m).c_str(), mm(m.com_std_y_m).c_str(),
      mm(m.correction_command_error_m).c_str(), mm(m.execution_error_m).c_str(),
      mm(m.release_com_to_line_m).c_str(), mm(m.transport_sag_m).c_str(), num(m.balanced).c_str(),
      num(m.slip_detected).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wabench: wrench-aware admittance control against a Bullet UR5e simulation"};
  app.require_subcommand(1);

  std::string config_path, out_dir;
  std::uint64_t seed = 0;
  long trial_index = -1;
  auto* run = app.add_subcommand("run", "run one trial (or trial K of a sweep) with its trace");
  run->add_option("config", config_path, "trial or sweep config (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--out", out_dir, "run folder (default results/<config>_<time>)");
  run->add_option("--seed", seed, "sensor-noise seed (overrides trial.seed)");
  run->add_option("--trial", trial_index, "with a sweep config: run its trial K alone");

  int threads = 0, trials = 0;
  bool resume = false, quiet = false;
  std::string shard = "1/1";
  auto* sweep = app.add_subcommand("sweep", "run a Monte Carlo sweep on all cores");
  sweep->add_option("config", config_path, "sweep config (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  sweep->add_option("--out", out_dir, "run folder (default results/<config>_<time>)");
  sweep->add_option("--threads", threads, "threads (default 0: all cores)")
      ->check(CLI::Range(0, 4096));
  sweep->add_option("--trials", trials, "trials per cell (overrides the config)")
      ->check(CLI::Range(1, 100000000));
  sweep->add_flag("--resume", resume, "continue a killed run in --out");
  sweep->add_option("--shard", shard, "run shard K of N (K/N)");
  sweep->add_flag("--quiet", quiet, "no summary table");

  std::vector<std::string> merge_inputs;
  auto* merge = app.add_subcommand("merge", "combine shard folders into one run folder");
  merge->add_option("--out", out_dir, "merged run folder")->required();
  merge->add_option("shards", merge_inputs, "shard run folders")->required();

  wabench::apps::ServeCommand serve(app);  // wabench_serve.cpp

  std::vector<std::string> compare_dirs, compare_metrics, fail_if;
  bool compare_json = false;
  double alpha = 0.05;
  auto* compare = app.add_subcommand("compare", "compare two run folders cell by cell (Welch)");
  compare->add_option("runs", compare_dirs, "run folders A and B")->required()->expected(2);
  compare->add_option("--metric", compare_metrics, "compare only these metrics (repeatable)");
  compare->add_option("--fail-if", fail_if,
                      "METRIC:DELTA: exit 1 if mean(B) - mean(A) goes beyond DELTA (above for "
                      "DELTA >= 0, below for DELTA < 0) significantly (repeatable)");
  compare->add_option("--alpha", alpha, "significance level of --fail-if (default 0.05)")
      ->check(CLI::Range(0.0, 1.0));
  compare->add_flag("--json", compare_json, "print JSON instead of a table");

  long bench_trials = 20;
  int repetitions = 3;
  std::vector<int> thread_counts{1, 2};
  auto* bench =
      app.add_subcommand("bench", "trials per second of a trial config at 1, 2, ... threads");
  bench->add_option("config", config_path, "trial config (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  bench->add_option("--trials", bench_trials, "trials per run (default 20)")
      ->check(CLI::Range(1, 100000000));
  bench->add_option("--threads", thread_counts, "thread counts (default 1 2)")
      ->check(CLI::Range(1, 4096));
  bool bench_traced = false, bench_phases = false;
  bench->add_flag("--phases", bench_phases,
                  "instead: the wall time per task phase over --trials trials on one thread");
  bench->add_flag("--traced", bench_traced,
                  "also time every run with each trial writing its trace (the cost of a trace)");
  bench->add_option("--repetitions", repetitions, "interleaved runs per thread count (default 3)")
      ->check(CLI::Range(1, 10000));

  std::string noise_trace;
  double noise_from = 0.0, noise_to = 0.0;
  hs::SensorNoiseOptions noise_options;
  auto* noise = app.add_subcommand(
      "sensor-noise",
      "white noise and drift of the wrist sensor per wrench component from a still stretch of a "
      "trace, and the controller.sensor keys to set");
  noise->add_option("trace", noise_trace, "trace CSV (wabench run, the UR5e runner)")
      ->required()
      ->check(CLI::ExistingFile);
  noise->add_option("--from", noise_from,
                    "start of the still stretch, trace time time_s [s] (default: the longest "
                    "still stretch)");
  noise->add_option("--to", noise_to, "end of the still stretch, trace time time_s [s]");
  const CLI::Validator positive(
      [](std::string& text) {
        double v = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        const bool ok =
            ec == std::errc() && end == text.data() + text.size() && v > 0.0 && std::isfinite(v);
        return ok ? std::string() : "got " + text + ", expected a number > 0";
      },
      "> 0");
  noise
      ->add_option("--still-speed", noise_options.still_speed_m_per_s,
                   "still: TCP speed at most this [m/s] (default 0.001)")
      ->check(positive);
  noise
      ->add_option("--still-rate", noise_options.still_rate_rad_per_s,
                   "still: TCP angular speed at most this [rad/s] (default 0.001)")
      ->check(positive);

  std::string metrics_source, metrics_config;
  std::vector<std::string> observed_text;
  auto* metrics = app.add_subcommand(
      "metrics",
      "complete a robot run folder with trials.csv and summary.json, or make a run folder from "
      "any trace (--config, --out)");
  metrics->add_option("source", metrics_source, "robot run folder, or a trace CSV")
      ->required()
      ->check(CLI::ExistingPath);
  metrics->add_option("--observed", observed_text,
                      "LAYER=balanced|toppled: the placement verdict seen on the robot "
                      "(repeatable; without it balanced stays empty)");
  metrics->add_option("--config", metrics_config, "with a trace: its trial config")
      ->check(CLI::ExistingFile);
  metrics->add_option("--out", out_dir, "with a trace: the run folder to make");

  std::string replay_run;
  std::vector<std::string> set_text;
  auto* replay = app.add_subcommand(
      "replay",
      "feed a run folder's recorded controller inputs back through the controller library, open "
      "loop: bit for bit unchanged, or a variant with --set");
  replay->add_option("run", replay_run, "run folder with trace.csv (robot or wabench run)")
      ->required()
      ->check(CLI::ExistingDirectory);
  replay->add_option("--set", set_text,
                     "PATH=VALUE: a controller parameter of the variant, e.g. "
                     "controller.com.remove_force_drift=false (repeatable)");
  replay->add_option("--out", out_dir, "run folder of the replay (trace, trials.csv)");

  std::string twin_run;
  auto* twin = app.add_subcommand(
      "twin", "simulate the twin of a recorded run and compare them phase by phase");
  twin->add_option("run", twin_run, "robot run folder")->required()->check(CLI::ExistingDirectory);
  twin->add_option("--out", out_dir, "twin run folder (default RUN/twin)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or argument exits 2, like a bad config.
    return app.exit(e) == 0 ? 0 : kExitConfigError;
  }
  if (serve.chosen()) return serve.run();

  try {
    if (*noise) {
      if (noise->count("--from") != 0) noise_options.from_s = noise_from;
      if (noise->count("--to") != 0) noise_options.to_s = noise_to;
      const auto report =
          hs::estimate_sensor_noise(hs::read_noise_trace(noise_trace), noise_options);
      std::printf("%s", hs::format_report(report).c_str());
      return 0;
    }
    if (*bench && bench_phases) return run_phase_profile(config_path, bench_trials);
    if (*bench)
      return run_bench(config_path, bench_trials, thread_counts, repetitions, bench_traced);
    if (*metrics) {
      std::vector<hs::Observation> observed;
      for (const auto& t : observed_text) observed.push_back(hs::parse_observation(t));
      if (fs::is_directory(metrics_source)) {
        if (!metrics_config.empty() || !out_dir.empty())
          throw wabench::config::ConfigError(
              "--config and --out go with a trace; a run folder is completed in place");
        print_trial(metrics_source, hs::complete_run_folder(metrics_source, observed));
        std::printf("wrote %s/trials.csv and summary.json\n", metrics_source.c_str());
      } else {
        if (metrics_config.empty() || out_dir.empty())
          throw wabench::config::ConfigError(
              "metrics of a trace file needs --config (its trial config) and --out (the run "
              "folder to make)");
        print_trial(out_dir,
                    hs::run_folder_from_trace(metrics_source, metrics_config, out_dir, observed));
      }
      return 0;
    }
    if (*replay) {
      std::vector<hs::ReplaySetting> settings;
      for (const auto& t : set_text) settings.push_back(hs::parse_replay_setting(t));
      const auto r = hs::replay_run_folder(replay_run, settings, out_dir);
      if (!r.variant) {
        if (r.difference) {
          const auto& d = *r.difference;
          std::printf("%s: replay differs at cycle %ld, column %s: recorded '%s', replayed '%s'\n",
                      replay_run.c_str(), d.cycle, d.column.c_str(), d.recorded.c_str(),
                      d.replayed.c_str());
          return 1;
        }
        std::printf(
            "%s: %ld cycles replayed; every recorded command and estimate reproduced bit for "
            "bit\n",
            replay_run.c_str(), r.cycles);
      } else {
        if (r.difference)
          std::printf("variant open loop from cycle %ld (first changed command: %s)\n",
                      r.difference->cycle, r.difference->column.c_str());
        else
          std::printf("variant: no command changed in %ld cycles\n", r.cycles);
      }
      if (!out_dir.empty()) {
        print_trial(r.variant ? "variant (open loop)" : "replay", r.metrics);
        std::printf("wrote %s\n", out_dir.c_str());
      }
      return 0;
    }
    if (*twin) {
      if (out_dir.empty()) out_dir = (fs::path(twin_run) / "twin").string();
      const auto report = hs::twin_run_folder(twin_run, out_dir);
      std::printf("%s", hs::format_twin_table(report).c_str());
      print_trial("run ", report.run_metrics);
      print_trial("twin", report.twin_metrics);
      std::printf("wrote %s/twin.json\n", out_dir.c_str());
      return report.passed() ? 0 : 1;
    }
    if (*compare) return run_compare(compare_dirs, compare_metrics, fail_if, alpha, compare_json);
    if (*merge) {
      hs::merge_sweeps(merge_inputs, out_dir);
      std::printf("merged %zu shards into %s\n", merge_inputs.size(), out_dir.c_str());
      print_summary(out_dir);
      return 0;
    }
    json config = wabench::config::read_json_file(config_path);
    const std::string base_dir = fs::path(config_path).parent_path().string();
    if (out_dir.empty()) out_dir = default_out(config_path);
    hs::SweepOptions options;
    options.out_dir = out_dir;
    options.progress = true;
    options.stop = &g_stop_requested;
    stop_on_signals();

    hs::SweepSpec spec;
    json effective;
    if (*run) {
      if (is_sweep(config)) {
        if (trial_index < 0)
          throw wabench::config::ConfigError(config_path +
                                             " is a sweep: give --trial K or use wabench sweep");
        const hs::SweepSpec full =
            hs::parse_sweep(config, base_dir.empty() ? "." : base_dir, trial_sweep_target());
        if (trial_index >= full.trial_count())
          throw wabench::config::ConfigError("--trial " + std::to_string(trial_index) +
                                             ": the sweep has " +
                                             std::to_string(full.trial_count()) + " trials");
        const hs::TrialPlan plan = hs::plan_trial(full, trial_index);
        spec.base = plan.config;
        spec.fixed_seed = plan.seed;
      } else {
        spec.base = hs::resolve_trial_config(config);
        spec.fixed_seed = spec.base.at("trial").at("seed").get<std::uint64_t>();
      }
      if (run->count("--seed") != 0) spec.fixed_seed = seed;
      spec.base["trial"]["seed"] = *spec.fixed_seed;
      spec.trace_trials = {0};
      options.trace_file = "trace.csv";
      options.threads = 1;
      effective = spec.base;
    } else if (hs::is_replay_sweep(config)) {
      if (trials > 0)
        throw wabench::config::ConfigError(
            "--trials: a replay sweep runs each recorded run once per cell (replay_runs)");
      std::tie(options.shard_index, options.shard_count) = parse_shard(shard);
      options.threads = threads;
      options.resume = resume;
      const auto report = hs::run_replay_sweep(config, base_dir.empty() ? "." : base_dir, options);
      if (report.stopped) {
        return report_stopped(config_path, out_dir, shard, trials, report.ran,
                              report.shard_trials - report.resumed);
      }
      std::printf("%s: %ld replays run, %ld resumed, %.1f s wall on %d threads\n", out_dir.c_str(),
                  report.ran, report.resumed, report.wall_s, report.threads);
      if (!quiet) print_summary(out_dir);
      return 0;
    } else {
      if (trials > 0) config["trials_per_cell"] = trials;
      spec = hs::parse_sweep(config, base_dir.empty() ? "." : base_dir, trial_sweep_target());
      std::tie(options.shard_index, options.shard_count) = parse_shard(shard);
      options.threads = threads;
      options.resume = resume;
      effective = config;
      effective.erase("base_file");
      effective["base"] = spec.stored_base();
      effective["trials_per_cell"] = spec.trials_per_cell;
    }
    const TrialRunner runner = trial_runner(spec);
    const auto report = hs::run_sweep(effective, spec, runner.columns, runner.trial, options);
    if (report.stopped) {
      return report_stopped(config_path, out_dir, shard, trials, report.ran,
                            report.shard_trials - report.resumed);
    }
    std::printf("%s: %ld trials run, %ld resumed, %.1f s wall, %.3f trials/s on %d threads\n",
                out_dir.c_str(), report.ran, report.resumed, report.wall_s, report.trials_per_s,
                report.threads);
    if (!quiet) print_summary(out_dir);
    return 0;
  } catch (const std::invalid_argument& e) {  // ConfigError too: every bad input exits 2
    std::cerr << "error: " << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
