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

// path is prefix or lies under it ("a.b" is under "a", as are "a[0]" and "a"; "ab" is not).
bool under(const std::string& path, const std::string& prefix) {
  if (path.compare(0, prefix.size(), prefix) != 0) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

// The preset section that path is the preset key of, or nullptr.
const PresetSection* preset_of(const SweepSpec& spec, const std::string& path) {
  for (const auto& p : spec.preset_sections)
    if (path == p.section + "." + p.key) return &p;
  return nullptr;
}

// The field of `section` that path sets ("force_noise_std_N" for sensor.force_noise_std_N[0]),
// or "" when path is not inside the section.
std::string field_in(const std::string& path, const std::string& section) {
  if (path == section || !under(path, section)) return "";
  const auto tokens = parse_json_path(path);
  const auto at = parse_json_path(section).size();
  const auto* key = std::get_if<std::string>(&tokens[at]);
  return key == nullptr ? "" : *key;
}

// The config of a trial with these axes at these values (the other axes at the base's). A
// section with a preset axis among them is rebuilt - the swept preset, the keys the base wrote
// in the section, then the section's fields the other axes set - and the result resolved again.
nlohmann::json configure(const SweepSpec& spec,
                         const std::vector<std::pair<std::size_t, nlohmann::json>>& values) {
  nlohmann::json config = spec.base;
  std::vector<const nlohmann::json*> presets(spec.preset_sections.size(), nullptr);
  for (const auto& [i, value] : values) {
    for (const auto& path : spec.axes[i].paths) {
      if (const PresetSection* p = preset_of(spec, path))
        presets[static_cast<std::size_t>(p - spec.preset_sections.data())] = &value;
      else
        json_set(config, path, value);
    }
  }
  bool rebuilt = false;
  for (std::size_t s = 0; s < presets.size(); ++s) {
    if (presets[s] == nullptr) continue;
    const PresetSection& p = spec.preset_sections[s];
    nlohmann::json section = p.written;
    for (const auto& [i, value] : values) {
      for (const auto& path : spec.axes[i].paths) {
        const std::string field = preset_of(spec, path) ? "" : field_in(path, p.section);
        if (!field.empty()) section[field] = json_at(config, p.section + "." + field);
      }
    }
    section[p.key] = *presets[s];
    json_set(config, p.section, section);
    rebuilt = true;
  }
  return rebuilt ? spec.resolve(config) : config;
}

// The axis's paths against the target: refused ones, preset keys on sampled axes and paths the
// base lacks are errors naming the axis.
void check_axis_paths(const SweepAxis& axis, const std::string& where, const SweepSpec& spec,
                      const SweepTarget& target) {
  for (const auto& path : axis.paths) {
    for (const auto& [prefix, reason] : target.refused_paths)
      if (under(path, prefix)) throw ConfigError(where + ": " + path + " " + reason);
    if (std::find(target.preset_paths.begin(), target.preset_paths.end(), path) !=
        target.preset_paths.end()) {
      if (axis.kind != AxisKind::kGrid)
        throw ConfigError(where + ": " + path +
                          " names a preset: sweep it with \"values\" (a list of names), not a "
                          "sampled range");
      continue;
    }
    try {
      json_at(spec.base, path);
    } catch (const ConfigError& e) {
      std::string hint;
      for (const auto& [prefix, text] : target.missing_path_hints)
        if (under(path, prefix)) hint = "; " + text;
      throw ConfigError(where + ": " + e.what() + hint);
    }
  }
}

}  // namespace

nlohmann::json SweepSpec::stored_base() const {
  nlohmann::json out = base;
  for (const auto& p : preset_sections) json_set(out, p.section, p.written);
  return out;
}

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
                      const ResolveFunction& resolve) {
  return parse_sweep(j, base_dir, SweepTarget{resolve, {}, {}, {}});
}

namespace {

// "set": {"a.b.c": value, ...} written into the base before it is resolved, so that keys that
// only make sense together (an axis is checked alone against the base) change at once.
void set_written(const nlohmann::json& set, nlohmann::json& base) {
  if (!set.is_object())
    throw ConfigError("invalid value at sweep.set: expected an object of \"dotted.path\": value");
  for (const auto& item : set.items()) {
    const std::string where = "sweep.set." + item.key();
    std::vector<PathToken> tokens;
    try {
      tokens = parse_json_path(item.key());
    } catch (const ConfigError& e) {
      throw ConfigError("invalid key " + where + ": " + e.what());
    }
    nlohmann::json* node = &base;
    std::string walked;
    for (const auto& token : tokens) {
      const std::string* key = std::get_if<std::string>(&token);
      if (key == nullptr)
        throw ConfigError("invalid key " + where + ": expected a dotted path of object keys");
      if (node->is_null()) *node = nlohmann::json::object();
      if (!node->is_object())
        throw ConfigError("invalid key " + where + ": " + walked + " is no object in the base");
      walked += (walked.empty() ? "" : ".") + *key;
      node = &(*node)[*key];
    }
    *node = item.value();
  }
}

// The base config as written: inline ("base") or from a file relative to base_dir, with "set"
// written into it.
nlohmann::json written_base(const nlohmann::json& j, const std::string& base_dir) {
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
  if (j.contains("set")) set_written(j.at("set"), base);
  return base;
}

// trials_per_cell and master_seed, where given.
void read_counts(const nlohmann::json& j, SweepSpec& spec) {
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
}

// One latin_hypercube entry: a dimension per element, all of group `group`.
void add_latin_hypercube(const nlohmann::json& a, const std::string& where, int group,
                         SweepSpec& spec, const SweepTarget& target) {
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
    axis.lhs_group = group;
    axis.lhs_dimension = static_cast<int>(d);
    check_axis_paths(axis, dw, spec, target);
    spec.axes.push_back(axis);
  }
}

// One grid or sampled axis: values, uniform, log_uniform or normal.
void add_axis(const nlohmann::json& a, const std::string& where, SweepSpec& spec,
              const SweepTarget& target) {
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
  check_axis_paths(axis, where, spec, target);
  spec.axes.push_back(axis);
}

void read_axes(const nlohmann::json& j, SweepSpec& spec, const SweepTarget& target) {
  int lhs_groups = 0;
  const nlohmann::json axes = j.value("axes", nlohmann::json::array());
  if (!axes.is_array()) throw ConfigError("sweep.axes: expected an array");
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto& a = axes[i];
    const std::string where = "sweep.axes[" + std::to_string(i) + "]";
    if (!a.is_object()) throw ConfigError(where + ": expected an object");
    if (a.contains("latin_hypercube")) {
      add_latin_hypercube(a, where, lhs_groups, spec, target);
      ++lhs_groups;
      continue;
    }
    add_axis(a, where, spec, target);
  }
}

void read_trace_trials(const nlohmann::json& j, SweepSpec& spec) {
  if (!j.contains("trace_trials")) return;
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

// Sections with a preset axis: what the base wrote there stays over every swept preset.
void collect_preset_sections(const nlohmann::json& base, SweepSpec& spec,
                             const SweepTarget& target) {
  for (const auto& axis : spec.axes) {
    for (const auto& path : axis.paths) {
      const bool preset = std::find(target.preset_paths.begin(), target.preset_paths.end(), path) !=
                          target.preset_paths.end();
      if (!preset || preset_of(spec, path) != nullptr) continue;
      PresetSection p;
      const std::size_t dot = path.rfind('.');
      p.section = path.substr(0, dot);
      p.key = path.substr(dot + 1);
      const nlohmann::json* written = nullptr;
      try {
        written = &json_at(base, p.section);
      } catch (const ConfigError&) {  // the base leaves the section out: nothing written
      }
      if (written != nullptr && written->is_object()) {
        for (const auto& item : written->items()) {
          // Keys at their resolved values (the resolver has checked them), the preset by name.
          const std::string field = p.section + "." + item.key();
          p.written[item.key()] = item.key() == p.key ? item.value() : json_at(spec.base, field);
        }
      }
      spec.preset_sections.push_back(p);
    }
  }
  for (const auto& p : spec.preset_sections)
    for (const auto& axis : spec.axes)
      for (const auto& path : axis.paths)
        if (path == p.section)
          throw ConfigError("sweep axis " + axis.name() + " sets " + p.section + " whole and " +
                            p.section + "." + p.key + " has an axis too: sweep one or the other");
}

// Up-front validation: every path exists with the right type, and every grid value and every
// sampled axis's bounds give a valid config.
void probe_axes(const SweepSpec& spec, const SweepTarget& target) {
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const auto& axis = spec.axes[i];
    std::vector<nlohmann::json> probes = axis.values;
    if (axis.kind != AxisKind::kGrid) {
      const bool bounded = axis.kind != AxisKind::kNormal;
      probes = {bounded ? axis.a : axis.a - 3.0 * axis.b, bounded ? axis.b : axis.a + 3.0 * axis.b};
    }
    for (const auto& value : probes) {
      try {
        target.resolve(configure(spec, {{i, value}}));
      } catch (const ConfigError& e) {
        throw ConfigError("sweep axis " + axis.name() + " = " + value.dump() + ": " + e.what());
      }
    }
  }
}

}  // namespace

SweepSpec parse_sweep(const nlohmann::json& j, const std::string& base_dir,
                      const SweepTarget& target) {
  if (!j.is_object()) throw ConfigError("a sweep config must be a JSON object");
  check_keys(j, "sweep",
             {"base", "base_file", "set", "axes", "trials_per_cell", "master_seed", "trace_trials",
              "description", "schema_version"});
  SweepSpec spec;
  const nlohmann::json base = written_base(j, base_dir);
  spec.base = target.resolve(base);
  spec.resolve = target.resolve;
  read_counts(j, spec);
  read_axes(j, spec, target);
  read_trace_trials(j, spec);
  collect_preset_sections(base, spec, target);
  probe_axes(spec, target);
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
    plan.axis_values.push_back(value);
  }
  std::vector<std::pair<std::size_t, nlohmann::json>> values;
  for (std::size_t i = 0; i < spec.axes.size(); ++i) values.emplace_back(i, plan.axis_values[i]);
  plan.config = configure(spec, values);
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
