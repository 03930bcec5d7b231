#include "harness/hardware/robot_run.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/run_files.hpp"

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

// A new run folder: absent or empty, never overwritten.
void create_folder(const std::string& dir, const std::string& option) {
  if (fs::exists(dir) && (!fs::is_directory(dir) || !fs::is_empty(dir)))
    throw ConfigError(option + " " + dir + " exists and is not an empty folder; choose another " +
                      option);
  fs::create_directories(dir);
}

json observed_json(const std::vector<Observation>& observed) {
  json j = json::object();
  for (const auto& o : observed) j[std::to_string(o.layer)] = o.balanced ? "balanced" : "toppled";
  return j;
}

void write_trace(const std::string& path, const trace::CsvTable& t) {
  trace::CsvFile file(path, t.header);
  std::string block;
  for (const auto& r : t.rows) {
    block += trace::join_csv_line(r);
    block += '\n';
    if (block.size() > (1u << 20)) {
      file.write_lines(block);
      block.clear();
    }
  }
  if (!block.empty()) file.write_lines(block);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int layer_count(const TrialConfig& c) {
  return c.controller.placement.layers;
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
  r.kind = r.manifest.value("kind", "");
  if (r.kind == "robot" || r.kind == "robot-dry-run")
    r.runner_stop = r.manifest.value("stop_reason", "");
  if (r.manifest.contains("observed")) {
    for (const auto& [layer, verdict] : r.manifest.at("observed").items())
      r.observed.push_back(parse_observation(layer + "=" + verdict.get<std::string>()));
  }
  r.trace = trace::read_csv(dir + "/trace.csv");
  if (r.trace.rows.empty()) throw ConfigError(dir + "/trace.csv holds no rows");
  return r;
}

TrialResult complete_run_folder(const std::string& dir, const std::vector<Observation>& observed) {
  // The runner holds this lock while it writes the folder.
  trace::RunFolderLock lock(dir);
  RecordedRun run = read_recorded_run(dir);
  if (run.kind != "robot" && run.kind != "robot-dry-run")
    throw ConfigError(dir + " is a run of kind '" + run.kind +
                      "', not a robot run: its trials.csv is the simulation's; make a new folder "
                      "from its trace with wabench metrics " +
                      dir + "/trace.csv --config " + dir + "/config.json --out DIR");
  const TrialConfig config = trial_config_from_json(run.config);
  const trace::TraceReader reader(run.trace, dir + "/trace.csv");
  const TrialResult result = metrics_from_trace(reader, config, observed, run.runner_stop);
  write_trial_files(dir, result, config.trial.seed, layer_count(config));
  run.manifest["observed"] = observed_json(observed);
  run.manifest["metrics_program_version"] = trace::build_info().version;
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
  const trace::CsvTable table = trace::read_csv(trace_path);
  const trace::TraceReader reader(table, trace_path);
  const TrialResult result = metrics_from_trace(reader, config, observed);
  create_folder(out_dir, "--out");
  trace::RunFolderLock lock(out_dir);
  trace::write_json_atomic(out_dir + "/config.json", resolved);
  json manifest = new_manifest("trace", resolved);
  manifest["source_trace"] = fs::absolute(trace_path).lexically_normal().string();
  manifest["source_trace_sha256"] = trace::sha256_hex(read_file(trace_path));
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
  const bool keep = !out_dir.empty();
  if (keep) create_folder(out_dir, "--out");
  ReplayResult result =
      replay_trace(run.trace, dir + "/trace.csv", run.config, settings, keep, run.runner_stop);
  if (!keep) return result;
  trace::RunFolderLock lock(out_dir);
  trace::write_json_atomic(out_dir + "/config.json", result.config);
  json set = json::array();
  for (const auto& s : settings) set.push_back({{"path", s.path}, {"value", s.value}});
  json manifest = new_manifest("replay", result.config);
  manifest["source_run"] = fs::absolute(dir).lexically_normal().string();
  manifest["source_config_hash"] = run.manifest.value("config_hash", "");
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
  write_trace(out_dir + "/trace.csv", result.trace);
  const TrialConfig config = trial_config_from_json(result.config);
  write_trial_files(out_dir, result.metrics, config.trial.seed, layer_count(config));
  manifest["completed"] = true;
  trace::write_json_atomic(out_dir + "/manifest.json", manifest);
  return result;
}

TwinReport twin_run_folder(const std::string& dir, const std::string& out_dir) {
  const RecordedRun run = read_recorded_run(dir);
  if (run.kind == "robot-dry-run")
    throw ConfigError(dir +
                      " is a dry run: the arm was commanded to stand still, so no twin moves "
                      "like it; record a run without --dry-run");
  const TrialConfig run_config = trial_config_from_json(run.config);
  TrialConfig config = run_config;
  const int latency = command_latency_from_trace(run.trace);
  if (latency >= 0) config.trial.command_latency_cycles = latency;
  create_folder(out_dir, "--out");
  trace::RunFolderLock lock(out_dir);
  const json twin_config = to_json(config);
  trace::write_json_atomic(out_dir + "/config.json", twin_config);
  json manifest = new_manifest("twin", twin_config);
  manifest["source_run"] = fs::absolute(dir).lexically_normal().string();
  manifest["source_config_hash"] = run.manifest.value("config_hash", "");
  manifest["command_latency_cycles"] = config.trial.command_latency_cycles;
  trace::write_json_atomic(out_dir + "/manifest.json", manifest);

  const TrialResult twin = run_trial(config, out_dir + "/trace.csv");
  write_trial_files(out_dir, twin, config.trial.seed, layer_count(config));
  const trace::TraceReader reader(run.trace, dir + "/trace.csv");
  const TrialResult run_metrics =
      metrics_from_trace(reader, run_config, run.observed, run.runner_stop);
  const trace::CsvTable twin_trace = trace::read_csv(out_dir + "/trace.csv");
  TwinReport report =
      compare_with_twin(run.trace, run_metrics, twin_trace, twin, config.twin.tolerances);
  report.command_latency_cycles = config.trial.command_latency_cycles;
  json j = to_json(report);
  j["run"] = manifest["source_run"];
  j["tolerances"] = config::write_section(config.twin.tolerances);
  trace::write_json_atomic(out_dir + "/twin.json", j);
  manifest["completed"] = true;
  manifest["passed"] = report.passed();
  trace::write_json_atomic(out_dir + "/manifest.json", manifest);
  return report;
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
    const ReplayResult r = replay_trace(run.trace, run.dir + "/trace.csv", run.config, settings,
                                        true, run.runner_stop);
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
