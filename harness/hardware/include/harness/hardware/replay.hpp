#pragma once
/// Replays a recorded run open loop: the recorded controller inputs of each trace row go back
/// through the controller library in order, with the row's dt (the robot's timestamp steps on a
/// robot trace, the control period in simulation), the runner's resets while the robot program
/// was not yet running, and the runner's safety clamp on a robot trace. Unchanged, a replay must
/// write every row exactly as recorded: the proof of which library drove the robot. With
/// settings (controller parameters) it is a variant: what that controller estimates and commands
/// from the same recorded data; after its first changed command the robot would have moved
/// differently, so everything after is open loop.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "harness/trial/trial.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {

/// --set PATH=VALUE: a controller parameter of the variant.
struct ReplaySetting {
  std::string path;
  nlohmann::json value;
};

/// Parses PATH=VALUE; VALUE is JSON (true, 0.5, [1, 2], "text") or else taken as a string.
/// Only controller.* paths (config::ConfigError otherwise).
ReplaySetting parse_replay_setting(const std::string& text);

/// The first field where the replay differs from the recording.
struct ReplayDifference {
  long cycle = 0;  ///< trace row, from 0
  std::string column;
  std::string recorded;
  std::string replayed;
};

struct ReplayResult {
  long cycles = 0;       ///< rows replayed
  bool variant = false;  ///< settings were applied
  /// Unchanged: the first field that differs (none: bit for bit). A variant: its first changed
  /// command (cmd_* column), where open loop begins.
  std::optional<ReplayDifference> difference;
  nlohmann::json config;  ///< the replayed config (settings applied, resolved)
  TrialResult metrics;    ///< of the replay's trace (when asked for)
};

/// Replays the trace at `recorded` with the run's config (its config.json) and the settings,
/// one row at a time. Every row of the recorded trace is checked, to its end also where the
/// replay stops early (std::invalid_argument naming the line; a trace written so far stays
/// behind, for the caller to remove). With `replay_trace_path`, the replay's trace is written there
/// as it goes and its metrics computed (observations as in metrics_from_trace); without, an
/// unchanged replay stops at the first difference.
ReplayResult replay_trace(const std::string& recorded, const nlohmann::json& run_config,
                          const std::vector<ReplaySetting>& settings,
                          const std::string& replay_trace_path, bool with_metrics,
                          const std::string& runner_stop = "");

/// The config of a replay: run_config resolved, the settings applied (ConfigError naming a bad
/// path or value).
nlohmann::json replay_config(const nlohmann::json& run_config,
                             const std::vector<ReplaySetting>& settings);

}  // namespace wabench::harness
