#include "harness/hardware/robot_run.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>

#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/run_files.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {
namespace {

namespace fs = std::filesystem;
using config::ConfigError;
using nlohmann::json;

// The fields every manifest of a folder made here starts with; completed once it is whole.
json new_manifest(const char* kind, const json& config) {
  const auto& b = trace::build_info();
  return {{"schema_version", trace::kResultSchemaVersion},
          {"kind", kind},
          {"config_hash", trace::config_hash(config)},
          {"program_version", b.version},
          {"build_type", b.build_type},
          {"compiler", b.compiler},
          {"completed", false}};
}

// Nothing half-written stays: a folder claimed for a failed command goes (its contents, if it
// was there before).
void discard_folder(const std::string& dir, bool existed) {
  std::error_code ec;
  if (!existed) {
    fs::remove_all(dir, ec);
    return;
  }
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename() != ".lock") fs::remove_all(entry.path(), ec);
}

// Observations merged by layer: the new one for a layer replaces the recorded one.
std::vector<Observation> merge_observations(std::vector<Observation> recorded,
                                            const std::vector<Observation>& given,
                                            std::vector<std::string>* replaced) {
  const auto name = [](bool balanced) { return balanced ? "balanced" : "toppled"; };
  for (const Observation& o : given) {
    auto same = std::find_if(recorded.begin(), recorded.end(),
                             [&o](const Observation& r) { return r.layer == o.layer; });
    if (same == recorded.end()) {
      recorded.push_back(o);
      continue;
    }
    if (replaced != nullptr && same->balanced != o.balanced)
      replaced->push_back("layer " + std::to_string(o.layer) + ": " + name(same->balanced) +
                          " replaced by " + name(o.balanced));
    *same = o;
  }
  std::sort(recorded.begin(), recorded.end(),
            [](const Observation& a, const Observation& b) { return a.layer < b.layer; });
  return recorded;
}

json observed_json(const std::vector<Observation>& observed) {
  json j = json::object();
  for (const auto& o : observed) j[std::to_string(o.layer)] = o.balanced ? "balanced" : "toppled";
  return j;
}

int layer_count(const TrialConfig& c) {
  return c.controller.placement.layers;
}

// The manifest's fields the tools read, by type; an unknown kind or trace schema refused.
void check_manifest(const json& m, const std::string& path) {
  if (!m.is_object()) throw ConfigError(path + ": expected a JSON object, got " + m.type_name());
  const auto need = [&](const char* key, bool ok, const std::string& expected) {
    if (m.contains(key) && !ok)
      throw ConfigError(path + ": " + key + " is " + m.at(key).dump() + ", expected " + expected);
  };
  const auto is_string = [&](const char* key) { return m.contains(key) && m.at(key).is_string(); };
  need("kind", is_string("kind"), "a string");
  need("stop_reason", is_string("stop_reason"), "a string");
  need("task", is_string("task"), "a string");
  bool observed_ok = m.contains("observed") && m.at("observed").is_object();
  if (observed_ok)
    for (const auto& [layer, verdict] : m.at("observed").items())
      observed_ok &= verdict.is_string();
  need("observed", observed_ok, "an object of layer: \"balanced\" or \"toppled\"");
  static const char* const kKinds[] = {"sweep", "robot",  "robot-dry-run",
                                       "trace", "replay", "twin"};
  const std::string kind = m.value("kind", "");
  if (std::find(std::begin(kKinds), std::end(kKinds), kind) == std::end(kKinds))
    throw ConfigError(path + ": kind \"" + kind +
                      "\" is no run of this project (sweep, robot, robot-dry-run, trace, replay, "
                      "twin)");
  if (m.contains("trace_schema_version")) {
    const json& v = m.at("trace_schema_version");
    if (!v.is_number_integer() || v.get<long long>() < trace::kOldestReadableSchema ||
        v.get<long long>() > trace::kTraceSchemaVersion)
      throw ConfigError(path + ": trace_schema_version " + v.dump() + ", expected " +
                        std::to_string(trace::kOldestReadableSchema) + " to " +
                        std::to_string(trace::kTraceSchemaVersion) +
                        " (the trace schemas this version reads)");
  }
}

// The controller and runner sections of config.json are what ran (the runner's manifest records
// their hashes); the scene may have been corrected to the measured truth.
void check_config_hashes(const json& manifest, const json& config, const std::string& dir) {
  for (const char* section : {"controller", "runner"}) {
    const std::string key = std::string(section) + "_hash";
    if (!manifest.contains(key)) continue;
    const json& recorded = manifest.at(key);
    const std::string now = trace::config_hash(config.value(section, json::object()));
    if (!recorded.is_string() || recorded.get<std::string>() != now)
      throw ConfigError(dir + "/config.json: its " + section + " section hashes to " + now +
                        ", but manifest.json records " + recorded.dump() + " (" + key +
                        ") for the run: the " + section +
                        " is not the one that ran (only the scene may be corrected)");
  }
}

}  // namespace

RecordedRun read_recorded_run(const std::string& dir) {
  RecordedRun r;
  r.dir = dir;
  for (const char* f : {"config.json", "manifest.json", "trace.csv"})
    if (!fs::exists(fs::path(dir) / f))
      throw ConfigError(dir + ": not a recorded run folder (no " + f +
                        "); ur5e_rtde_runner --out and wabench run write one");
  r.manifest = config::read_json_file(dir + "/manifest.json");
  r.config = config::read_json_file(dir + "/config.json");
  check_manifest(r.manifest, dir + "/manifest.json");
  check_config_hashes(r.manifest, r.config, dir);
  r.kind = r.manifest.value("kind", "");
  // A tool identification's folder (ur5e_rtde_runner --identify-tool) holds no task.
  if (r.manifest.contains("task") &&
      (!r.manifest.at("task").is_string() || r.manifest.at("task") != "pick_place"))
    throw ConfigError(dir + "/manifest.json: task " + r.manifest.at("task").dump() +
                      " is no pick-and-place task: metrics, replay and twin take a task run (a "
                      "tool identification's result is its tool.json)");
  if (r.kind == "robot" || r.kind == "robot-dry-run")
    r.runner_stop = r.manifest.value("stop_reason", "");
  if (r.manifest.contains("observed")) {
    for (const auto& [layer, verdict] : r.manifest.at("observed").items())
      r.observed.push_back(parse_observation(layer + "=" + verdict.get<std::string>()));
  }
  r.trace_path = dir + "/trace.csv";
  return r;
}

TrialResult complete_run_folder(const std::string& dir, const std::vector<Observation>& given,
                                CompletionNotes* notes) {
  // The runner holds this lock while it writes the folder.
  trace::RunFolderLock lock(dir);
  RecordedRun run = read_recorded_run(dir);
  const std::vector<Observation> observed =
      merge_observations(run.observed, given, notes != nullptr ? &notes->replaced : nullptr);
  if (run.kind != "robot" && run.kind != "robot-dry-run")
    throw ConfigError(dir + " is a run of kind '" + run.kind +
                      "', not a robot run: its trials.csv is the simulation's; make a new folder "
                      "from its trace with wabench metrics " +
                      dir + "/trace.csv --config " + dir + "/config.json --out DIR");
  const TrialConfig config = trial_config_from_json(run.config);
  trace::TraceReader reader(run.trace_path);
  const TrialResult result = metrics_from_trace(reader, config, observed, run.runner_stop);
  if (notes != nullptr) notes->gaps = reader.gaps();
  write_trial_files(dir, result, config.trial.seed, layer_count(config));
  run.manifest["observed"] = observed_json(observed);
  run.manifest["metrics_program_version"] = trace::build_info().version;
  // Differs from config_hash where the scene was corrected after the run.
  run.manifest["metrics_config_hash"] = trace::config_hash(run.config);
  trace::write_json_atomic(dir + "/manifest.json", run.manifest);
  return result;
}

TrialResult run_folder_from_trace(const std::string& trace_path, const std::string& config_path,
                                  const std::string& out_dir,
                                  const std::vector<Observation>& observed) {
  const json given = config::read_json_file(config_path);
  if (given.contains("axes") || given.contains("base") || given.contains("base_file"))
    throw ConfigError(config_path + " is a sweep; --config takes the trial config of the trace");
  const json resolved = resolve_trial_config(given);
  const TrialConfig config = trial_config_from_json(resolved);
  trace::TraceReader reader(trace_path);
  const TrialResult result = metrics_from_trace(reader, config, observed);
  const auto lock = trace::claim_run_folder(out_dir, "--out");
  trace::write_json_atomic(out_dir + "/config.json", resolved);
  json manifest = new_manifest("trace", resolved);
  manifest["source_trace"] = fs::absolute(trace_path).lexically_normal().string();
  manifest["source_trace_sha256"] = trace::sha256_file_hex(trace_path);
  manifest["observed"] = observed_json(observed);
  trace::write_json_atomic(out_dir + "/manifest.json", manifest);
  fs::copy_file(trace_path, out_dir + "/trace.csv");
  write_trial_files(out_dir, result, config.trial.seed, layer_count(config));
  manifest["completed"] = true;
  trace::write_json_atomic(out_dir + "/manifest.json", manifest);
  return result;
}

ReplayResult replay_run_folder(const std::string& dir, const std::vector<ReplaySetting>& settings,
                               const std::string& out_dir) {
  const RecordedRun run = read_recorded_run(dir);
  if (out_dir.empty())
    return replay_trace(run.trace_path, run.config, settings, "", false, run.runner_stop);
  const bool existed = fs::exists(out_dir);
  const auto lock = trace::claim_run_folder(out_dir, "--out");
  try {
    // The replay's trace is written as it is replayed; the folder is complete when the
    // manifest says so.
    const ReplayResult result = replay_trace(run.trace_path, run.config, settings,
                                             out_dir + "/trace.csv", true, run.runner_stop);
    trace::write_json_atomic(out_dir + "/config.json", result.config);
    json set = json::array();
    for (const auto& s : settings) set.push_back({{"path", s.path}, {"value", s.value}});
    json manifest = new_manifest("replay", result.config);
    manifest["source_run"] = fs::absolute(dir).lexically_normal().string();
    manifest["source_config_hash"] = trace::config_hash(run.config);
    manifest["source_manifest_config_hash"] = run.manifest.value("config_hash", "");
    manifest["source_kind"] = run.kind;
    manifest["settings"] = set;
    manifest["open_loop"] = result.variant;
    manifest["cycles"] = result.cycles;
    if (result.variant) {
      manifest["bit_for_bit"] = nullptr;
    } else {
      manifest["bit_for_bit"] = !result.difference.has_value();
    }
    if (result.difference)
      manifest[result.variant ? "first_changed_command" : "first_difference"] = {
          {"cycle", result.difference->cycle},
          {"column", result.difference->column},
          {"recorded", result.difference->recorded},
          {"replayed", result.difference->replayed}};
    trace::write_json_atomic(out_dir + "/manifest.json", manifest);
    const TrialConfig config = trial_config_from_json(result.config);
    write_trial_files(out_dir, result.metrics, config.trial.seed, layer_count(config));
    manifest["completed"] = true;
    trace::write_json_atomic(out_dir + "/manifest.json", manifest);
    return result;
  } catch (...) {
    discard_folder(out_dir, existed);
    throw;
  }
}

TwinReport twin_run_folder(const std::string& dir, const std::string& out_dir,
                           const std::string& out_option) {
  const RecordedRun run = read_recorded_run(dir);
  if (run.kind == "robot-dry-run")
    throw ConfigError(dir +
                      " is a dry run: the arm was commanded to stand still, so no twin moves "
                      "like it; record a run without --dry-run");
  const TrialConfig run_config = trial_config_from_json(run.config);
  // The run is checked (its trace read whole, its metrics) before anything is simulated.
  trace::TraceReader reader(run.trace_path);
  const TrialResult run_metrics =
      metrics_from_trace(reader, run_config, run.observed, run.runner_stop);
  TrialConfig config = run_config;
  const int latency = command_latency_from_trace(run.trace_path);
  if (latency >= 0) config.trial.command_latency_cycles = latency;
  const bool existed = fs::exists(out_dir);
  const auto lock = trace::claim_run_folder(out_dir, out_option);
  try {
    const json twin_config = to_json(config);
    trace::write_json_atomic(out_dir + "/config.json", twin_config);
    json manifest = new_manifest("twin", twin_config);
    manifest["source_run"] = fs::absolute(dir).lexically_normal().string();
    manifest["source_config_hash"] = trace::config_hash(run.config);
    manifest["source_manifest_config_hash"] = run.manifest.value("config_hash", "");
    manifest["command_latency_cycles"] = config.trial.command_latency_cycles;
    trace::write_json_atomic(out_dir + "/manifest.json", manifest);

    const TrialResult twin = run_trial(config, out_dir + "/trace.csv");
    write_trial_files(out_dir, twin, config.trial.seed, layer_count(config));
    TwinReport report = compare_with_twin(run.trace_path, run_metrics, out_dir + "/trace.csv", twin,
                                          config.twin.tolerances);
    report.command_latency_cycles = config.trial.command_latency_cycles;
    report.gaps = reader.gaps();
    json j = to_json(report);
    j["run"] = manifest["source_run"];
    j["tolerances"] = config::write_section(config.twin.tolerances);
    trace::write_json_atomic(out_dir + "/twin.json", j);
    manifest["completed"] = true;
    manifest["passed"] = report.passed();
    trace::write_json_atomic(out_dir + "/manifest.json", manifest);
    return report;
  } catch (...) {
    discard_folder(out_dir, existed);
    throw;
  }
}

bool is_replay_sweep(const json& config) {
  return config.is_object() && config.contains("replay_runs");
}

SweepReport run_replay_sweep(const json& config, const std::string& base_dir,
                             const SweepOptions& options) {
  for (const auto& item : config.items())
    if (item.key() != "replay_runs" && item.key() != "axes" && item.key() != "description")
      throw ConfigError("unknown key " + item.key() +
                        " in a replay sweep (known: replay_runs, axes, description)");
  const json& list = config.at("replay_runs");
  if (!list.is_array() || list.empty())
    throw ConfigError("replay_runs: expected a non-empty list of recorded run folders");
  std::vector<RecordedRun> runs;
  json paths = json::array();
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_string())
      throw ConfigError("replay_runs[" + std::to_string(i) + "]: expected a folder path");
    fs::path p = list[i].get<std::string>();
    if (p.is_relative()) p = fs::path(base_dir) / p;
    runs.push_back(read_recorded_run(p.lexically_normal().string()));
    paths.push_back(runs.back().dir);
  }
  const json axes = config.value("axes", json::array());
  for (const auto& a : axes) {
    std::vector<std::string> names;
    if (a.contains("path")) names.push_back(a.at("path").get<std::string>());
    if (a.contains("paths"))
      for (const auto& p : a.at("paths")) names.push_back(p.get<std::string>());
    if (a.contains("latin_hypercube"))
      for (const auto& d : a.at("latin_hypercube")) names.push_back(d.value("path", ""));
    for (const auto& n : names)
      if (n.rfind("controller.", 0) != 0)
        throw ConfigError("replay sweep axis " + n +
                          ": a replay changes controller parameters only (controller.*)");
  }
  SweepSpec spec = parse_sweep(json{{"base", resolve_trial_config(runs.front().config)},
                                    {"axes", axes},
                                    {"trials_per_cell", static_cast<int>(runs.size())}},
                               base_dir, ResolveFunction(resolve_trial_config));
  int layers = 1;
  for (const auto& r : runs)
    layers = std::max(layers, layer_count(trial_config_from_json(r.config)));
  std::vector<std::string> columns = metric_names();
  for (auto& n : layer_metric_names(layers)) columns.push_back(std::move(n));

  const TrialFunction trial = [&](const TrialPlan& plan, const std::string&) {
    const RecordedRun& run = runs.at(static_cast<std::size_t>(plan.replicate));
    std::vector<ReplaySetting> settings;
    for (std::size_t a = 0; a < spec.axes.size(); ++a)
      for (const auto& p : spec.axes[a].paths) settings.push_back({p, plan.axis_values[a]});
    const ReplayResult r =
        replay_trace(run.trace_path, run.config, settings, "", true, run.runner_stop);
    TrialOutcome o;
    o.status = r.metrics.status;
    o.metrics = metric_values(r.metrics.metrics);
    const auto lv = layer_metric_values(r.metrics.layers, layers);
    o.metrics.insert(o.metrics.end(), lv.begin(), lv.end());
    o.sim_time_s = r.metrics.sim_time_s;
    return o;
  };
  json effective = {{"replay_runs", paths},
                    {"base", spec.stored_base()},
                    {"axes", axes},
                    {"trials_per_cell", spec.trials_per_cell}};
  if (config.contains("description")) effective["description"] = config.at("description");
  return run_sweep(effective, spec, columns, trial, options);
}

}  // namespace wabench::harness
