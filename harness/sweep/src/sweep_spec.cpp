#include "harness/sweep/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "controller/number_text.hpp"
#include "harness/sweep/json_path.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::harness {
namespace {

using config::ConfigError;

double number(const nlohmann::json& j, const std::string& where) {
  if (!j.is_number())
    throw ConfigError("invalid value at " + where + ": got " + j.dump() + ", expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw ConfigError("invalid value at " + where + ": not finite");
  return v;
}

std::pair<double, double> pair_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 2)
    throw ConfigError("invalid value at " + where + ": got " + j.dump() + ", expected [a, b]");
  return {number(j[0], where + "[0]"), number(j[1], where + "[1]")};
}

std::vector<std::string> axis_paths(const nlohmann::json& a, const std::string& where) {
  std::vector<std::string> paths;
  if (a.contains("path")) {
    if (!a.at("path").is_string()) throw ConfigError(where + ".path: expected a string");
    paths.push_back(a.at("path").get<std::string>());
  }
  if (a.contains("paths")) {
    if (!a.at("paths").is_array() || a.at("paths").empty())
      throw ConfigError(where + ".paths: expected a non-empty array of strings");
    for (const auto& p : a.at("paths")) {
      if (!p.is_string()) throw ConfigError(where + ".paths: expected strings");
      paths.push_back(p.get<std::string>());
    }
  }
  if (paths.empty()) throw ConfigError(where + ": an axis needs \"path\" or \"paths\"");
  return paths;
}

void check_keys(const nlohmann::json& j, const std::string& where,
                std::initializer_list<const char*> known) {
  for (const auto& item : j.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || item.key() == k;
    if (!ok) throw ConfigError("unknown key " + where + "." + item.key());
  }
}

double uniform01(std::uint64_t seed) {
  return static_cast<double>(splitmix64(seed) >> 11) * 0x1.0p-53;
}

}  // namespace

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

long SweepSpec::cell_count() const {
  long cells = 1;
  for (const auto& a : axes)
    if (a.kind == AxisKind::kGrid) cells *= static_cast<long>(a.values.size());
  return cells;
}

SweepSpec parse_sweep(const nlohmann::json& j, const std::string& base_dir,
                      const std::function<nlohmann::json(const nlohmann::json&)>& resolve) {
  if (!j.is_object()) throw ConfigError("a sweep config must be a JSON object");
  check_keys(j, "sweep",
             {"base", "base_file", "axes", "trials_per_cell", "master_seed", "trace_trials",
              "description", "schema_version"});
  SweepSpec spec;
  if (j.contains("base") == j.contains("base_file"))
    throw ConfigError("sweep: give exactly one of \"base\" and \"base_file\"");
  nlohmann::json base = j.contains("base") ? j.at("base") : nlohmann::json();
  if (j.contains("description") && !j.at("description").is_string())
    throw ConfigError("invalid value at sweep.description: got " + j.at("description").dump() +
                      ", expected a string");
  if (j.contains("base_file")) {
    if (!j.at("base_file").is_string())
      throw ConfigError("invalid value at sweep.base_file: got " + j.at("base_file").dump() +
                        ", expected a file name (string)");
    const std::string file = j.at("base_file").get<std::string>();
    base = config::read_json_file(file.rfind('/', 0) == 0 ? file : base_dir + "/" + file);
  }
  spec.base = resolve(base);
  if (j.contains("trials_per_cell")) {
    const auto& t = j.at("trials_per_cell");
    if (!t.is_number_integer() || t.get<long>() < 1)
      throw ConfigError("invalid value at sweep.trials_per_cell: expected an integer >= 1");
    spec.trials_per_cell = t.get<int>();
  }
  if (j.contains("master_seed")) {
    const auto& s = j.at("master_seed");
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<long long>() >= 0))
      throw ConfigError("invalid value at sweep.master_seed: expected an integer >= 0");
    spec.master_seed = s.get<std::uint64_t>();
  }
  int lhs_groups = 0;
  const nlohmann::json axes = j.value("axes", nlohmann::json::array());
  if (!axes.is_array()) throw ConfigError("sweep.axes: expected an array");
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto& a = axes[i];
    const std::string where = "sweep.axes[" + std::to_string(i) + "]";
    if (!a.is_object()) throw ConfigError(where + ": expected an object");
    if (a.contains("latin_hypercube")) {
      check_keys(a, where, {"latin_hypercube"});
      const auto& dims = a.at("latin_hypercube");
      if (!dims.is_array() || dims.empty())
        throw ConfigError(where + ".latin_hypercube: expected a non-empty array");
      for (std::size_t d = 0; d < dims.size(); ++d) {
        const std::string dw = where + ".latin_hypercube[" + std::to_string(d) + "]";
        check_keys(dims[d], dw, {"path", "paths", "range"});
        SweepAxis axis;
        axis.kind = AxisKind::kLatinHypercube;
        axis.paths = axis_paths(dims[d], dw);
        std::tie(axis.a, axis.b) = pair_of(dims[d].at("range"), dw + ".range");
        axis.lhs_group = lhs_groups;
        axis.lhs_dimension = static_cast<int>(d);
        spec.axes.push_back(axis);
      }
      ++lhs_groups;
      continue;
    }
    check_keys(a, where, {"path", "paths", "values", "uniform", "log_uniform", "normal"});
    SweepAxis axis;
    axis.paths = axis_paths(a, where);
    int kinds = 0;
    if (a.contains("values")) {
      ++kinds;
      axis.kind = AxisKind::kGrid;
      if (!a.at("values").is_array() || a.at("values").empty())
        throw ConfigError(where + ".values: expected a non-empty array");
      for (const auto& v : a.at("values")) axis.values.push_back(v);
    }
    if (a.contains("uniform")) {
      ++kinds;
      axis.kind = AxisKind::kUniform;
      std::tie(axis.a, axis.b) = pair_of(a.at("uniform"), where + ".uniform");
      if (!(axis.a <= axis.b))
        throw ConfigError(where + ".uniform: got [" + controller::number_text(axis.a) + ", " +
                          controller::number_text(axis.b) +
                          "], expected [low, high] with low <= high");
    }
    if (a.contains("log_uniform")) {
      ++kinds;
      axis.kind = AxisKind::kLogUniform;
      std::tie(axis.a, axis.b) = pair_of(a.at("log_uniform"), where + ".log_uniform");
      if (!(axis.a > 0.0 && axis.b > 0.0))
        throw ConfigError(where + ".log_uniform: bounds must be > 0");
      if (!(axis.a <= axis.b))
        throw ConfigError(where + ".log_uniform: got [" + controller::number_text(axis.a) + ", " +
                          controller::number_text(axis.b) +
                          "], expected [low, high] with low <= high");
    }
    if (a.contains("normal")) {
      ++kinds;
      axis.kind = AxisKind::kNormal;
      std::tie(axis.a, axis.b) = pair_of(a.at("normal"), where + ".normal");
      if (!(axis.b >= 0.0)) throw ConfigError(where + ".normal: std must be >= 0");
    }
    if (kinds != 1)
      throw ConfigError(where + ": give exactly one of values, uniform, log_uniform, normal");
    spec.axes.push_back(axis);
  }
  if (j.contains("trace_trials")) {
    if (!j.at("trace_trials").is_array())
      throw ConfigError("invalid value at sweep.trace_trials: expected an array of trial indices");
    for (const auto& t : j.at("trace_trials")) {
      if (!t.is_number_integer() || t.get<long long>() < 0 ||
          t.get<long long>() >= spec.trial_count())
        throw ConfigError("invalid value at sweep.trace_trials: got " + t.dump() +
                          ", expected trial indices 0-" + std::to_string(spec.trial_count() - 1));
      spec.trace_trials.push_back(t.get<long>());
    }
  }
  // Up-front validation: every path exists with the right type, and every grid value and every
  // sampled axis's bounds give a valid config.
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const auto& axis = spec.axes[i];
    std::vector<nlohmann::json> probes = axis.values;
    if (axis.kind != AxisKind::kGrid) {
      const bool bounded = axis.kind != AxisKind::kNormal;
      probes = {bounded ? axis.a : axis.a - 3.0 * axis.b, bounded ? axis.b : axis.a + 3.0 * axis.b};
    }
    for (const auto& value : probes) {
      nlohmann::json probe = spec.base;
      for (const auto& path : axis.paths) json_set(probe, path, value);
      try {
        resolve(probe);
      } catch (const ConfigError& e) {
        throw ConfigError("sweep axis " + axis.name() + " = " + value.dump() + ": " + e.what());
      }
    }
  }
  return spec;
}

TrialPlan plan_trial(const SweepSpec& spec, long index) {
  TrialPlan plan;
  plan.index = index;
  plan.cell = index / spec.trials_per_cell;
  plan.replicate = static_cast<int>(index % spec.trials_per_cell);
  plan.seed = spec.fixed_seed
                  ? *spec.fixed_seed
                  : splitmix64(spec.master_seed ^ splitmix64(static_cast<std::uint64_t>(index)));
  plan.config = spec.base;
  long rest = plan.cell;
  // Grid axes: the last grid axis varies fastest.
  std::vector<std::size_t> grid_choice(spec.axes.size(), 0);
  for (std::size_t i = spec.axes.size(); i-- > 0;) {
    const auto& axis = spec.axes[i];
    if (axis.kind != AxisKind::kGrid) continue;
    const long n = static_cast<long>(axis.values.size());
    grid_choice[i] = static_cast<std::size_t>(rest % n);
    rest /= n;
  }
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const auto& axis = spec.axes[i];
    const std::uint64_t axis_seed =
        splitmix64(plan.seed ^ splitmix64(0xa5a5a5a5ULL + static_cast<std::uint64_t>(i)));
    nlohmann::json value;
    switch (axis.kind) {
      case AxisKind::kGrid:
        value = axis.values[grid_choice[i]];
        break;
      case AxisKind::kUniform:
        value = axis.a + (axis.b - axis.a) * uniform01(axis_seed);
        break;
      case AxisKind::kLogUniform:
        value = std::exp(std::log(axis.a) +
                         (std::log(axis.b) - std::log(axis.a)) * uniform01(axis_seed));
        break;
      case AxisKind::kNormal: {
        // Box-Muller from two independent uniforms; no library distribution, so results do not
        // depend on the standard library's implementation.
        const double u1 = std::max(uniform01(axis_seed), 1e-300);
        const double u2 = uniform01(axis_seed ^ 0x5bd1e995ULL);
        value = axis.a + axis.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
        break;
      }
      case AxisKind::kLatinHypercube: {
        // Stratum of this replicate: a permutation per (cell, group, dimension).
        const auto n = static_cast<std::size_t>(spec.trials_per_cell);
        std::vector<std::size_t> perm(n);
        std::iota(perm.begin(), perm.end(), std::size_t{0});
        std::uint64_t s =
            splitmix64(spec.master_seed ^ splitmix64(static_cast<std::uint64_t>(plan.cell)) ^
                       (static_cast<std::uint64_t>(axis.lhs_group) << 32) ^
                       static_cast<std::uint64_t>(axis.lhs_dimension));
        for (std::size_t k = n; k-- > 1;) {  // Fisher-Yates with SplitMix draws
          s = splitmix64(s);
          std::swap(perm[k], perm[static_cast<std::size_t>(s % (k + 1))]);
        }
        const double u = (static_cast<double>(perm[static_cast<std::size_t>(plan.replicate)]) +
                          uniform01(axis_seed)) /
                         static_cast<double>(n);
        value = axis.a + (axis.b - axis.a) * u;
        break;
      }
    }
    for (const auto& path : axis.paths) json_set(plan.config, path, value);
    plan.axis_values.push_back(value);
  }
  // A grid over trial.seed names the seeds outright (e.g. seeds 1-10 of a scenario).
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const auto& paths = spec.axes[i].paths;
    if (spec.axes[i].kind == AxisKind::kGrid &&
        std::find(paths.begin(), paths.end(), "trial.seed") != paths.end()) {
      plan.seed = plan.axis_values[i].get<std::uint64_t>();
    }
  }
  return plan;
}

}  // namespace wabench::harness
