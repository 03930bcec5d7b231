#pragma once
/// Runs a sweep's trials on all cores (OpenMP, one trial - and so one simulated world - per
/// thread at a time) into a run folder, writing rows as they finish; resumes a killed run;
/// runs a deterministic shard; merges shard folders; summarizes per cell.
///
/// Run folder: config.json (the effective sweep, base resolved), manifest.json, trials.csv
/// (index, cell, replicate, seed, one column per axis, status, metrics; nothing clock-dependent;
/// sorted by index once the run completes), timings.csv (index, trial_wall_s, sim_time_s,
/// physics_steps), summary.json, and trace_<index>.csv for the trials the config names.

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/sweep/sweep_spec.hpp"

namespace wabench::harness {

/// What one trial returns.
struct TrialOutcome {
  std::string status = "ok";    ///< "ok" or the reason it failed (no commas)
  std::vector<double> metrics;  ///< in the order of the metric names given to run_sweep
  double sim_time_s = 0.0;
  long physics_steps = 0;
};

/// Runs the trial of plan; writes a trace to trace_path when it is not empty. Must be safe to
/// call from several threads at once (each call builds its own world).
using TrialFunction =
    std::function<TrialOutcome(const TrialPlan& plan, const std::string& trace_path)>;

struct SweepOptions {
  std::string out_dir;
  int threads = 0;  ///< 0: all cores
  bool resume = false;
  int shard_index = 1;    ///< K of --shard K/N (1-based)
  int shard_count = 1;    ///< N
  bool progress = false;  ///< done/total, trials/s, ETA on stderr
  /// File name of a trial's trace in the folder; "{index}" is replaced by the trial index.
  std::string trace_file = "trace_{index}.csv";
  /// Set (by a signal handler) to stop early: no trial starts once it is set, the running ones
  /// finish and are written, and run_sweep returns with SweepReport::stopped, the folder left
  /// as a killed run leaves it (--resume continues it).
  const std::atomic<bool>* stop = nullptr;
};

struct SweepReport {
  long shard_trials = 0;  ///< trials in this shard
  long ran = 0;           ///< run now
  long resumed = 0;       ///< found complete in the folder
  double wall_s = 0.0;
  double trials_per_s = 0.0;
  int threads = 1;
  bool stopped = false;  ///< SweepOptions::stop ended the run before every trial ran
};

/// Runs (or resumes) the sweep. `config` is the effective sweep JSON (stored as config.json
/// and hashed). Throws config::ConfigError for a folder that belongs to another config or
/// shard, or that exists without --resume.
SweepReport run_sweep(const nlohmann::json& config, const SweepSpec& spec,
                      const std::vector<std::string>& metric_names, const TrialFunction& trial,
                      const SweepOptions& options);

/// Combines shard folders of one sweep into out_dir, identical (trials.csv, summary.json) to
/// an unsharded run. Throws ConfigError if they come from different configs, overlap or miss
/// trials.
void merge_sweeps(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// summary.json content of a run folder, from its trials.csv: per cell its axis values and,
/// per metric, count, mean, std, median, p95, min, max and the 95 % interval of the mean; plus
/// the share of trials with status ok and of balanced ones.
nlohmann::json summarize_folder(const std::string& dir);

/// The shard a trial belongs to (1-based): trials are dealt round-robin.
inline int shard_of(long index, int shard_count) {
  return static_cast<int>(index % shard_count) + 1;
}

}  // namespace wabench::harness
