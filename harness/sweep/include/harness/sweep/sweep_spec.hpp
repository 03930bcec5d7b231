#pragma once
/// A sweep: a base trial config plus axes, trials per cell and one master seed. Every trial is
/// reproducible from (spec, trial index) alone: its cell, its sampled values and its seed are
/// functions of the index, never of the thread or shard that runs it.
///
/// JSON form:
///   { "base": {trial config} | "base_file": "relative/or/absolute.json",
///     "axes": [ {"path": "controller.admittance.stiffness_N_per_m[2]", "values": [100, 300]},
///               {"paths": ["a", "b"], "values": [...]},        // several fields, one value
///               {"path": "...", "uniform": [lo, hi]},           // sampled per trial
///               {"path": "...", "log_uniform": [lo, hi]},
///               {"path": "...", "normal": [mean, std]},
///               {"latin_hypercube": [{"path": "...", "range": [lo, hi]}, ...]} ],
///     "trials_per_cell": 10, "master_seed": 1, "trace_trials": [0, 5] }
/// Grid axes ("values") span the cells; sampled axes are drawn per trial inside a cell; a Latin
/// hypercube stratifies its dimensions over the trials of each cell.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace wabench::harness {

enum class AxisKind { kGrid, kUniform, kLogUniform, kNormal, kLatinHypercube };

struct SweepAxis {
  AxisKind kind = AxisKind::kGrid;
  std::vector<std::string> paths;      ///< fields set to this axis's value
  std::vector<nlohmann::json> values;  ///< grid values
  double a = 0.0, b = 0.0;             ///< lo/hi, or mean/std
  int lhs_group = -1;                  ///< Latin hypercube group and its dimension
  int lhs_dimension = 0;
  std::string name() const { return paths.front(); }
};

struct SweepSpec {
  nlohmann::json base;  ///< the base trial config
  std::vector<SweepAxis> axes;
  int trials_per_cell = 1;
  std::uint64_t master_seed = 1;
  std::vector<long> trace_trials;  ///< trial indices that write a trace
  /// A grid axis on "trial.seed" gives its trials that seed (e.g. seeds 1-10 of a scenario).
  /// When set, every trial uses this seed instead of one derived from (master_seed, index):
  /// a single `wabench run` of a trial config with its own seed.
  std::optional<std::uint64_t> fixed_seed;

  long cell_count() const;
  long trial_count() const { return cell_count() * trials_per_cell; }
};

/// One planned trial.
struct TrialPlan {
  long index = 0;
  long cell = 0;
  int replicate = 0;
  std::uint64_t seed = 0;
  std::vector<nlohmann::json> axis_values;  ///< per axis, in spec order
  nlohmann::json config;                    ///< base with the axis values applied
};

/// Reads a sweep (ConfigError naming the key for bad input). base_dir resolves base_file.
/// `resolve` turns a trial config into its resolved form (every field with its default) and
/// throws ConfigError for bad values; it is applied to the base and, with each axis's extreme
/// values, before any trial runs, so unknown paths, wrong types and out-of-range values are
/// reported up front.
SweepSpec parse_sweep(const nlohmann::json& j, const std::string& base_dir,
                      const std::function<nlohmann::json(const nlohmann::json&)>& resolve);

/// The plan of trial `index` (0 <= index < trial_count()).
TrialPlan plan_trial(const SweepSpec& spec, long index);

/// SplitMix64 step, the seed mixer used throughout.
std::uint64_t splitmix64(std::uint64_t x);

}  // namespace wabench::harness
