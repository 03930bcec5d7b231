#include "harness/hardware/replay.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "harness/hardware/trace_metrics.hpp"
#include "harness/sweep/json_path.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/runner/runner_params.hpp"
#include "robot/runner/safety.hpp"

namespace wabench::harness {
namespace {

namespace ctl = controller;

std::vector<std::string> split_fields(const std::string& line) {
  // Trace rows hold numbers and phase names: no quoting.
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Two fields hold the same double, bit for bit, however they were written: a trace recorded by
// a version that formatted numbers otherwise (e.g. 17 digits where 16 read back) still replays.
bool same_number(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  char* end_a = nullptr;
  char* end_b = nullptr;
  const double x = std::strtod(a.c_str(), &end_a);
  const double y = std::strtod(b.c_str(), &end_b);
  if (end_a != a.c_str() + a.size() || end_b != b.c_str() + b.size()) return false;
  std::uint64_t bx = 0, by = 0;
  std::memcpy(&bx, &x, sizeof x);
  std::memcpy(&by, &y, sizeof y);
  return bx == by;
}

}  // namespace

ReplaySetting parse_replay_setting(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw config::ConfigError(
        "--set '" + text + "': expected PATH=VALUE, e.g. controller.com.remove_force_drift=false");
  ReplaySetting s;
  s.path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  s.value = nlohmann::json::parse(value, nullptr, false);
  if (s.value.is_discarded()) s.value = value;
  if (s.path.rfind("controller.", 0) != 0)
    throw config::ConfigError("--set " + s.path +
                              ": a replay changes controller parameters only (controller.*); the "
                              "recorded inputs fix the robot, the scene and the sensor");
  return s;
}

nlohmann::json replay_config(const nlohmann::json& run_config,
                             const std::vector<ReplaySetting>& settings) {
  nlohmann::json j = resolve_trial_config(run_config);
  for (const auto& s : settings) {
    if (s.path.rfind("controller.", 0) != 0)
      throw config::ConfigError(s.path + ": a replay changes controller parameters only");
    json_set(j, s.path, s.value);
  }
  return resolve_trial_config(j);
}

ReplayResult replay_trace(const std::string& recorded, const nlohmann::json& run_config,
                          const std::vector<ReplaySetting>& settings,
                          const std::string& replay_trace_path, bool with_metrics,
                          const std::string& runner_stop) {
  ReplayResult result;
  result.variant = !settings.empty();
  result.config = replay_config(run_config, settings);
  const TrialConfig config = trial_config_from_json(result.config);
  trace::TraceReader reader(recorded);
  const bool write_trace = !replay_trace_path.empty();
  const bool whole = write_trace || with_metrics;  // else it may stop at the first difference
  std::optional<trace::CsvFile> replayed;
  if (write_trace) replayed.emplace(replay_trace_path, trace::trace_header());
  std::string block;  // whole rows, written about a megabyte at a time
  std::optional<runner::SafetySupervisor> safety;
  const double period = config.controller.safety.nominal_period_s;
  ctl::WrenchAwareController controller(config.controller);
  ctl::ControllerOutput out;
  const auto& header = reader.header();
  TraceMetrics metrics(config, {});
  std::string line;
  double last_timestamp = 0.0;
  bool robot_trace = false;
  while (reader.next()) {
    const std::size_t i = reader.row();
    const ctl::ControllerInput in = reader.input();
    const auto robot = reader.robot();
    const auto truth = reader.truth();
    if (i == 0 && robot) {
      robot_trace = true;
      safety.emplace(runner::runner_params_from_json(config.runner).safety);
    }
    // As the runner steps: dt from the robot's timestamps, the first at the period.
    const double dt = robot_trace && i > 0 ? in.timestamp_s - last_timestamp : period;
    last_timestamp = in.timestamp_s;
    if (robot && !robot->program_running) controller.reset();
    controller.step(in, dt, out);
    if (safety) safety->clamp(out);
    line.clear();
    trace::append_trace_row(line,
                            {&in, &out, truth ? &*truth : nullptr, robot ? &*robot : nullptr});
    const std::vector<std::string> fields = split_fields(line);
    const auto& rec = reader.fields();
    ++result.cycles;
    if (!result.difference) {
      for (std::size_t c = 0; c < header.size() && c < fields.size(); ++c) {
        if (fields[c] == rec[c] || same_number(fields[c], rec[c])) continue;
        if (result.variant && header[c].rfind("cmd_", 0) != 0) continue;
        result.difference = ReplayDifference{static_cast<long>(i), header[c], rec[c], fields[c]};
        break;
      }
      if (result.difference && !result.variant && !whole) break;
    }
    if (with_metrics) metrics.add(in, out, truth);
    if (!write_trace) continue;
    block += line;
    block += '\n';
    if (block.size() >= (1u << 20)) {
      replayed->write_lines(block);
      block.clear();
    }
  }
  // A replay that stopped at its first difference still checks the rest of the recording.
  reader.read_to_end();
  if (write_trace) replayed->write_lines(block);
  if (with_metrics) result.metrics = metrics.finish(runner_stop);
  return result;
}

}  // namespace wabench::harness
