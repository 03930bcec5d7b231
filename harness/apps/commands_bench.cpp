// wabench bench: trials per second of a trial config at several thread counts, or (--phases)
// where a trial's wall time goes, task phase by task phase.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "harness/results/stats.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"
#include "trial_sweep.hpp"

namespace wabench::apps {
namespace {

namespace hs = harness;
namespace fs = std::filesystem;
using nlohmann::json;

// A trial config (not a sweep) as a sweep of one cell of `trials` trials.
hs::SweepSpec one_cell_spec(const std::string& config_path, const json& config, long trials) {
  if (is_sweep(config)) throw config::ConfigError(config_path + ": expected a trial config");
  hs::SweepSpec spec;
  spec.base = hs::resolve_trial_config(config);
  spec.trials_per_cell = static_cast<int>(trials);
  return spec;
}

// Where a trial's time goes, per task phase: `trials` trials of the config (seeds from master
// seed 1) one after the other on this thread, each phase's wall time (controller, command,
// physics) and simulated time summed over them, and the settling after the task.
int run_phase_profile(const std::string& config_path, long trials) {
  const json config = config::read_json_file(config_path);
  const hs::SweepSpec spec = one_cell_spec(config_path, config, trials);
  std::array<double, controller::kPhaseCount> wall{}, sim{};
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
      line(controller::phase_name(static_cast<controller::Phase>(p)), wall[p], sim[p]);
  line("settling", settle_wall, settle_sim);
  line("total", total, total_sim);
  return 0;
}

// Per thread count (in the order given), one entry per round.
struct BenchSeries {
  std::vector<double> rate;        // trials/s
  std::vector<double> trial_s;     // mean wall time of a trial
  std::vector<double> busy;        // share of the threads' time spent inside trials
  std::vector<double> speedup;     // rate over the round's rate at the first thread count
  std::vector<double> trace_cost;  // traced trial time over the untraced (--traced)
};

void print_bench_medians(const std::string& config_path, long trials, int repetitions,
                         const std::vector<int>& thread_counts,
                         const std::vector<BenchSeries>& series, double sim_s_per_trial,
                         bool traced) {
  std::printf("%s, %ld trials per run, %d repetitions (medians; speed-up range over rounds):\n",
              config_path.c_str(), trials, repetitions);
  for (std::size_t i = 0; i < thread_counts.size(); ++i) {
    const BenchSeries& s = series[i];
    const double median = hs::summarize(s.rate).median;
    const auto speedup = hs::summarize(s.speedup);
    std::printf(
        "  threads %d: %.3f trials/s (%.1fx real time per thread), trial %.3f s, busy %.1f %%, "
        "speed-up %.2fx [%.2f, %.2f], 1000 trials in %.0f s\n",
        thread_counts[i], median, median * sim_s_per_trial / static_cast<double>(thread_counts[i]),
        hs::summarize(s.trial_s).median, 100.0 * hs::summarize(s.busy).median, speedup.median,
        speedup.min, speedup.max, 1000.0 / median);
    if (traced)
      std::printf(
          "    traced: a trial writing its trace takes %.2fx an untraced one [%.2f, %.2f]\n",
          hs::summarize(s.trace_cost).median, hs::summarize(s.trace_cost).min,
          hs::summarize(s.trace_cost).max);
  }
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
  json config = config::read_json_file(config_path);
  const hs::SweepSpec spec = one_cell_spec(config_path, config, trials);
  const json effective = {{"base", spec.base}, {"trials_per_cell", trials}};
  const TrialRunner runner = trial_runner(spec);
  const fs::path scratch =
      fs::temp_directory_path() / ("wabench_bench_" + std::to_string(::getpid()));
  const std::size_t n = thread_counts.size();
  std::vector<BenchSeries> series(n);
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
    for (const auto& row : trace::read_csv(scratch.string() + "/timings.csv").rows) {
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
      BenchSeries& s = series[i];
      double traced_trial_s = 0.0;
      if (traced && rep % 2 == 1) traced_trial_s = one_run(traced_spec, thread_counts[i]).second;
      const auto [report, mean_trial_s] = one_run(spec, thread_counts[i]);
      if (traced && rep % 2 == 0) traced_trial_s = one_run(traced_spec, thread_counts[i]).second;
      if (traced) {
        s.trace_cost.push_back(traced_trial_s / mean_trial_s);
        std::printf("rep %d threads %d: traced trial %.3f s (%.2fx the untraced)\n", rep + 1,
                    thread_counts[i], traced_trial_s, traced_trial_s / mean_trial_s);
      }
      const double wall_in_trials = mean_trial_s * static_cast<double>(report.ran);
      const double busy_share = wall_in_trials / (thread_counts[i] * report.wall_s);
      round[i] = report.trials_per_s;
      s.rate.push_back(report.trials_per_s);
      s.trial_s.push_back(mean_trial_s);
      s.busy.push_back(busy_share);
      std::printf(
          "rep %d threads %d: %ld trials in %.2f s, %.3f trials/s, trial %.3f s, busy %.1f %%\n",
          rep + 1, thread_counts[i], report.ran, report.wall_s, report.trials_per_s, mean_trial_s,
          100.0 * busy_share);
    }
    for (std::size_t i = 0; i < n; ++i) series[i].speedup.push_back(round[i] / round[0]);
  }
  fs::remove_all(scratch);
  print_bench_medians(config_path, trials, repetitions, thread_counts, series, sim_s_per_trial,
                      traced);
  return 0;
}

class BenchCommand final : public Command {
 public:
  explicit BenchCommand(CLI::App& app)
      : Command(app, "bench", "trials per second of a trial config at 1, 2, ... threads") {
    command_->add_option("config", config_path_, "trial config (JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    command_->add_option("--trials", trials_, "trials per run (default 20)")
        ->check(CLI::Range(1, 100000000));
    command_->add_option("--threads", thread_counts_, "thread counts (default 1 2)")
        ->check(CLI::Range(1, 4096));
    command_->add_flag("--phases", phases_,
                       "instead: the wall time per task phase over --trials trials on one thread");
    command_->add_flag("--traced", traced_,
                       "also time every run with each trial writing its trace (the cost of a "
                       "trace)");
    command_
        ->add_option("--repetitions", repetitions_, "interleaved runs per thread count (default 3)")
        ->check(CLI::Range(1, 10000));
  }

  int run() override {
    if (phases_) return run_phase_profile(config_path_, trials_);
    return run_bench(config_path_, trials_, thread_counts_, repetitions_, traced_);
  }

 private:
  std::string config_path_;
  long trials_ = 20;
  std::vector<int> thread_counts_{1, 2};
  int repetitions_ = 3;
  bool phases_ = false;
  bool traced_ = false;
};

}  // namespace

std::unique_ptr<Command> make_bench_command(CLI::App& app) {
  return std::make_unique<BenchCommand>(app);
}

}  // namespace wabench::apps
