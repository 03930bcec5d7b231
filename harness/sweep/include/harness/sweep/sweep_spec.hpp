#pragma once
/// A sweep: a base trial config plus axes, trials per cell and one master seed. Every trial is
/// reproducible from (spec, trial index) alone: its cell, its sampled values and its seed are
/// functions of the index, never of the thread or shard that runs it.
///
/// JSON form:
///   { "base": {trial config} | "base_file": "relative/or/absolute.json",
///     "set": {"controller.slip.creep_check": "excited", ...},  // written into the base first
///     "axes": [ {"path": "controller.admittance.stiffness_N_per_m[2]", "values": [100, 300]},
///               {"paths": ["a", "b"], "values": [...]},        // several fields, one value
///               {"path": "...", "uniform": [lo, hi]},           // sampled per trial
///               {"path": "...", "log_uniform": [lo, hi]},
///               {"path": "...", "normal": [mean, std]},
///               {"latin_hypercube": [{"path": "...", "range": [lo, hi]}, ...]} ],
///     "trials_per_cell": 10, "master_seed": 1, "trace_trials": [0, 5] }
/// Grid axes ("values") span the cells; sampled axes are drawn per trial inside a cell; a Latin
/// hypercube stratifies its dimensions over the trials of each cell.
///
/// Axes set fields of the resolved base (every field with its default), so a path must exist
/// there with the value's type. A preset key (SweepTarget::preset_paths, e.g. "sensor.preset")
/// is no field of the resolved form, yet is an axis: each trial's section is then the swept
/// preset with the base's explicit keys of that section (those it names besides the preset) on
/// top, and the values of the section's other axes on top of those.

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

/// A section whose preset a grid axis sweeps (e.g. "sensor" for "sensor.preset").
struct PresetSection {
  std::string section;  ///< path of the section: "sensor"
  std::string key;      ///< the preset's key in it: "preset"
  /// The base's section as written: its preset if it names one, and its explicit keys at their
  /// resolved values. These keys stay applied over every swept preset.
  nlohmann::json written = nlohmann::json::object();
};

using ResolveFunction = std::function<nlohmann::json(const nlohmann::json&)>;

struct SweepSpec {
  nlohmann::json base;  ///< the base trial config, resolved
  std::vector<SweepAxis> axes;
  int trials_per_cell = 1;
  std::uint64_t master_seed = 1;
  std::vector<long> trace_trials;  ///< trial indices that write a trace
  /// A grid axis on "trial.seed" gives its trials that seed (e.g. seeds 1-10 of a scenario).
  /// When set, every trial uses this seed instead of one derived from (master_seed, index):
  /// a single `wabench run` of a trial config with its own seed.
  std::optional<std::uint64_t> fixed_seed;
  /// Sections with a preset axis; a trial's config is resolved again once its section is
  /// rebuilt from the swept preset (with `resolve`, set by parse_sweep).
  std::vector<PresetSection> preset_sections;
  ResolveFunction resolve;

  long cell_count() const;
  long trial_count() const { return cell_count() * trials_per_cell; }
  /// The base as a sweep's config.json stores it (and so as its config hash sees it): `base`,
  /// with each section of preset_sections as the base wrote it, so that the stored sweep reads
  /// back to the same trials and bases that name different keys of such a section differ.
  nlohmann::json stored_base() const;
};

/// One planned trial.
struct TrialPlan {
  long index = 0;
  long cell = 0;
  int replicate = 0;
  std::uint64_t seed = 0;
  std::vector<nlohmann::json> axis_values;  ///< per axis, in spec order (a preset: its name)
  nlohmann::json config;                    ///< base with the axis values applied, resolved
};

/// What parse_sweep knows of the configs it sweeps.
struct SweepTarget {
  /// Turns a config into its resolved form (every field with its default); throws ConfigError
  /// for bad values.
  ResolveFunction resolve;
  /// Keys that choose where a section's fields start, as "section.key" ("sensor.preset"): grid
  /// axes only.
  std::vector<std::string> preset_paths;
  /// Paths a config accepts that no axis may set (nor anything under them), each with the text
  /// that follows the path in the error: why, and what to sweep instead.
  std::vector<std::pair<std::string, std::string>> refused_paths;
  /// Text added to the error for a path under one of these that the base does not have.
  std::vector<std::pair<std::string, std::string>> missing_path_hints;
};

/// Reads a sweep (ConfigError naming the key for bad input). base_dir resolves base_file.
/// target.resolve is applied to the base and, with each axis's extreme values, before any trial
/// runs, so unknown or refused paths, wrong types and out-of-range values (an unknown preset
/// name too) are reported up front.
SweepSpec parse_sweep(const nlohmann::json& j, const std::string& base_dir,
                      const SweepTarget& target);
/// The same with a target that knows only how to resolve.
SweepSpec parse_sweep(const nlohmann::json& j, const std::string& base_dir,
                      const ResolveFunction& resolve);

/// The plan of trial `index` (0 <= index < trial_count()).
TrialPlan plan_trial(const SweepSpec& spec, long index);

/// SplitMix64 step, the seed mixer used throughout.
std::uint64_t splitmix64(std::uint64_t x);

}  // namespace wabench::harness
