// wabench run, sweep, merge and compare: one trial with its trace, Monte Carlo sweeps (trial
// sweeps and replay sweeps) on all cores, shard merging, and two run folders compared cell by cell.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <tuple>
#include <utility>

#include "command.hpp"
#include "controller/number_text.hpp"
#include "harness/hardware/robot_run.hpp"
#include "harness/sweep/compare.hpp"
#include "robot/config/json_fields.hpp"
#include "trial_sweep.hpp"

namespace wabench::apps {
namespace {

namespace hs = harness;
namespace fs = std::filesystem;
using config::ConfigError;
using controller::table_number_text;
using nlohmann::json;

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

// How to go on with a stopped sweep: the command line that resumes it.
struct ResumeHint {
  std::string config_path;
  std::string out_dir;
  std::string shard;
  int trials = 0;
};

// After a stopped sweep: what happened and how to go on; the exit code.
int report_stopped(const ResumeHint& hint, long ran, long pending) {
  const int signal_number = g_stop_signal;
  std::string same = hint.shard == "1/1" ? "" : " --shard " + hint.shard;
  if (hint.trials > 0) same += " --trials " + std::to_string(hint.trials);
  std::fprintf(stderr,
               "wabench sweep: stopped by %s after %ld of the %ld trials left; every finished "
               "trial is in %s. Continue with: wabench sweep %s --out %s --resume%s\n",
               signal_number == SIGINT ? "SIGINT" : "SIGTERM", ran, pending, hint.out_dir.c_str(),
               hint.config_path.c_str(), hint.out_dir.c_str(), same.c_str());
  return 128 + (signal_number == SIGINT ? SIGINT : SIGTERM);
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
    throw ConfigError("--shard '" + text +
                      "': expected K/N with whole numbers 1 <= K <= N, e.g. 2/8");
  return {k, n};
}

// Sweeps over trial configs: the resolver plus the keys the resolved form leaves out.
hs::SweepTarget trial_sweep_target() {
  const auto& paths = hs::trial_config_paths();
  return {hs::resolve_trial_config, paths.presets, paths.refused, paths.missing_hints};
}

// A summary cell's value times scale, 3 decimals; "-" where it is missing.
std::string summary_number(const json& v, double scale) {
  if (!v.is_number()) return "-";
  return controller::number_text_fixed(v.get<double>() * scale, 3);
}

// A compact table of the summary: per cell, its grid values and key metrics (mean [95 % CI]).
void print_summary(const std::string& dir) {
  const json s = config::read_json_file(dir + "/summary.json");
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
                  summary_number(m["mean"], c.scale).c_str(),
                  summary_number(m["ci95_low"], c.scale).c_str(),
                  summary_number(m["ci95_high"], c.scale).c_str(),
                  summary_number(m["median"], c.scale).c_str(),
                  summary_number(m["p95"], c.scale).c_str());
    }
  }
}

// What run and sweep share before their spec: the config, the folder it lives in (where a
// sweep's base_file is found), and sweep options that write to out_dir (made up when empty) and
// stop between trials on SIGTERM / SIGINT.
struct SweepStart {
  json config;
  std::string base_dir;
  hs::SweepOptions options;
};

SweepStart start_sweep(const std::string& config_path, std::string& out_dir) {
  SweepStart s;
  s.config = config::read_json_file(config_path);
  const std::string base_dir = fs::path(config_path).parent_path().string();
  s.base_dir = base_dir.empty() ? "." : base_dir;
  if (out_dir.empty()) out_dir = default_out(config_path);
  s.options.out_dir = out_dir;
  s.options.progress = true;
  s.options.stop = &g_stop_requested;
  stop_on_signals();
  return s;
}

// Runs a trial sweep, reports it and (unless quiet) prints its summary; the exit code.
int run_trial_sweep(const json& effective, const hs::SweepSpec& spec,
                    const hs::SweepOptions& options, const ResumeHint& hint, bool quiet) {
  const TrialRunner runner = trial_runner(spec);
  const auto report = hs::run_sweep(effective, spec, runner.columns, runner.trial, options);
  if (report.stopped) return report_stopped(hint, report.ran, report.shard_trials - report.resumed);
  std::printf("%s: %ld trials run, %ld resumed, %.1f s wall, %.3f trials/s on %d threads\n",
              options.out_dir.c_str(), report.ran, report.resumed, report.wall_s,
              report.trials_per_s, report.threads);
  if (!quiet) print_summary(options.out_dir);
  return 0;
}

class RunCommand final : public Command {
 public:
  explicit RunCommand(CLI::App& app)
      : Command(app, "run", "run one trial (or trial K of a sweep) with its trace") {
    command_->add_option("config", config_path_, "trial or sweep config (JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    command_->add_option("--out", out_dir_, "run folder (default results/<config>_<time>)");
    command_->add_option("--seed", seed_, "sensor-noise seed (overrides trial.seed)");
    command_->add_option("--trial", trial_index_, "with a sweep config: run its trial K alone");
  }

  int run() override {
    SweepStart start = start_sweep(config_path_, out_dir_);
    hs::SweepSpec spec;
    if (is_sweep(start.config)) {
      if (trial_index_ < 0)
        throw ConfigError(config_path_ + " is a sweep: give --trial K or use wabench sweep");
      const hs::SweepSpec full =
          hs::parse_sweep(start.config, start.base_dir, trial_sweep_target());
      if (trial_index_ >= full.trial_count())
        throw ConfigError("--trial " + std::to_string(trial_index_) + ": the sweep has " +
                          std::to_string(full.trial_count()) + " trials");
      const hs::TrialPlan plan = hs::plan_trial(full, trial_index_);
      spec.base = plan.config;
      spec.fixed_seed = plan.seed;
    } else {
      spec.base = hs::resolve_trial_config(start.config);
      spec.fixed_seed = spec.base.at("trial").at("seed").get<std::uint64_t>();
    }
    if (command_->count("--seed") != 0) spec.fixed_seed = seed_;
    spec.base["trial"]["seed"] = *spec.fixed_seed;
    spec.trace_trials = {0};
    start.options.trace_file = "trace.csv";
    start.options.threads = 1;
    const json effective = spec.base;
    // A stopped run resumes as a sweep of one trial, without --shard or --trials.
    return run_trial_sweep(effective, spec, start.options, {config_path_, out_dir_, "1/1", 0},
                           /*quiet=*/false);
  }

 private:
  std::string config_path_;
  std::string out_dir_;
  std::uint64_t seed_ = 0;
  long trial_index_ = -1;
};

class SweepCommand final : public Command {
 public:
  explicit SweepCommand(CLI::App& app)
      : Command(app, "sweep", "run a Monte Carlo sweep on all cores") {
    command_->add_option("config", config_path_, "sweep config (JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    command_->add_option("--out", out_dir_, "run folder (default results/<config>_<time>)");
    command_->add_option("--threads", threads_, "threads (default 0: all cores)")
        ->check(CLI::Range(0, 4096));
    command_->add_option("--trials", trials_, "trials per cell (overrides the config)")
        ->check(CLI::Range(1, 100000000));
    command_->add_flag("--resume", resume_, "continue a killed run in --out");
    command_->add_option("--shard", shard_, "run shard K of N (K/N)");
    command_->add_flag("--quiet", quiet_, "no summary table");
  }

  int run() override {
    SweepStart start = start_sweep(config_path_, out_dir_);
    if (hs::is_replay_sweep(start.config)) return run_replay_sweep(start);
    if (trials_ > 0) start.config["trials_per_cell"] = trials_;
    const hs::SweepSpec spec = hs::parse_sweep(start.config, start.base_dir, trial_sweep_target());
    shard_options(start.options);
    json effective = start.config;
    effective.erase("base_file");
    effective["base"] = spec.stored_base();
    effective["trials_per_cell"] = spec.trials_per_cell;
    return run_trial_sweep(effective, spec, start.options, hint(), quiet_);
  }

 private:
  ResumeHint hint() const { return {config_path_, out_dir_, shard_, trials_}; }

  void shard_options(hs::SweepOptions& options) const {
    std::tie(options.shard_index, options.shard_count) = parse_shard(shard_);
    options.threads = threads_;
    options.resume = resume_;
  }

  int run_replay_sweep(SweepStart& start) const {
    if (trials_ > 0)
      throw ConfigError(
          "--trials: a replay sweep runs each recorded run once per cell (replay_runs)");
    shard_options(start.options);
    const auto report = hs::run_replay_sweep(start.config, start.base_dir, start.options);
    if (report.stopped)
      return report_stopped(hint(), report.ran, report.shard_trials - report.resumed);
    std::printf("%s: %ld replays run, %ld resumed, %.1f s wall on %d threads\n", out_dir_.c_str(),
                report.ran, report.resumed, report.wall_s, report.threads);
    if (!quiet_) print_summary(out_dir_);
    return 0;
  }

  std::string config_path_;
  std::string out_dir_;
  int threads_ = 0;
  int trials_ = 0;
  bool resume_ = false;
  bool quiet_ = false;
  std::string shard_ = "1/1";
};

class MergeCommand final : public Command {
 public:
  explicit MergeCommand(CLI::App& app)
      : Command(app, "merge", "combine shard folders into one run folder") {
    command_->add_option("--out", out_dir_, "merged run folder")->required();
    command_->add_option("shards", inputs_, "shard run folders")->required();
  }

  int run() override {
    hs::merge_sweeps(inputs_, out_dir_);
    std::printf("merged %zu shards into %s\n", inputs_.size(), out_dir_.c_str());
    print_summary(out_dir_);
    return 0;
  }

 private:
  std::string out_dir_;
  std::vector<std::string> inputs_;
};

class CompareCommand final : public Command {
 public:
  explicit CompareCommand(CLI::App& app)
      : Command(app, "compare", "compare two run folders cell by cell (Welch)") {
    command_->add_option("runs", dirs_, "run folders A and B")->required()->expected(2);
    command_->add_option("--metric", metrics_, "compare only these metrics (repeatable)");
    command_->add_option("--fail-if", fail_if_,
                         "METRIC:DELTA: exit 1 if mean(B) - mean(A) goes beyond DELTA (above for "
                         "DELTA >= 0, below for DELTA < 0) significantly (repeatable)");
    command_->add_option("--alpha", alpha_, "significance level of --fail-if (default 0.05)")
        ->check(CLI::Range(0.0, 1.0));
    command_->add_flag("--json", as_json_, "print JSON instead of a table");
  }

  // Exit 1 when a --fail-if rule finds a regression.
  int run() override {
    const hs::Comparison c = hs::compare_runs(dirs_.at(0), dirs_.at(1), metrics_);
    std::vector<hs::FailRule> rules;
    for (const auto& f : fail_if_) rules.push_back(hs::parse_fail_rule(f));
    const auto regressions = hs::find_regressions(c, rules, alpha_);
    if (as_json_)
      std::printf("%s\n", hs::to_json(c, regressions).dump(2).c_str());
    else
      print_table(c);
    for (const auto& r : regressions) {
      std::fprintf(stderr, "regression: %s changed by %s (limit %s) in cell %s, p = %s\n",
                   r.rule.metric.c_str(), table_number_text(r.difference).c_str(),
                   table_number_text(r.rule.delta).c_str(), r.axes.dump().c_str(),
                   table_number_text(r.p_value).c_str());
    }
    return regressions.empty() ? 0 : 1;
  }

 private:
  static void print_table(const hs::Comparison& c) {
    std::printf("A = %s\nB = %s\n", c.dir_a.c_str(), c.dir_b.c_str());
    for (const auto& cell : c.cells) {
      std::printf("cell %s\n", cell.axes.dump().c_str());
      std::printf("  %-28s %5s %11s %5s %11s %11s %24s %9s\n", "metric", "n_A", "mean_A", "n_B",
                  "mean_B", "B-A", "95 % CI of B-A", "p");
      for (const auto& m : cell.metrics) {
        const std::string ci = m.welch.valid ? "[" + table_number_text(m.welch.ci95_low) + ", " +
                                                   table_number_text(m.welch.ci95_high) + "]"
                                             : "-";
        std::printf("  %-28s %5d %11s %5d %11s %11s %24s %9s\n", m.metric.c_str(), m.a.count,
                    table_number_text(m.a.mean).c_str(), m.b.count,
                    table_number_text(m.b.mean).c_str(),
                    table_number_text(m.b.mean - m.a.mean).c_str(), ci.c_str(),
                    m.welch.valid ? table_number_text(m.welch.p_value).c_str() : "-");
      }
    }
    for (const auto& axes : c.only_in_a) std::printf("only in A: cell %s\n", axes.dump().c_str());
    for (const auto& axes : c.only_in_b) std::printf("only in B: cell %s\n", axes.dump().c_str());
  }

  std::vector<std::string> dirs_;
  std::vector<std::string> metrics_;
  std::vector<std::string> fail_if_;
  double alpha_ = 0.05;
  bool as_json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_run_command(CLI::App& app) {
  return std::make_unique<RunCommand>(app);
}
std::unique_ptr<Command> make_sweep_command(CLI::App& app) {
  return std::make_unique<SweepCommand>(app);
}
std::unique_ptr<Command> make_merge_command(CLI::App& app) {
  return std::make_unique<MergeCommand>(app);
}
std::unique_ptr<Command> make_compare_command(CLI::App& app) {
  return std::make_unique<CompareCommand>(app);
}

}  // namespace wabench::apps
