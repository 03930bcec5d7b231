#pragma once
/// Run folders of recorded runs (ur5e_rtde_runner --out, or any wabench run folder with a
/// trace.csv): completing them with metrics, making one from a bare trace, replaying them, their
/// simulated twin, and replay sweeps (a sweep whose trials are recorded runs and whose axes are
/// controller parameters).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/hardware/replay.hpp"
#include "harness/hardware/trace_metrics.hpp"
#include "harness/hardware/twin.hpp"
#include "harness/sweep/sweep_runner.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {

/// A recorded run folder read back.
struct RecordedRun {
  std::string dir;
  nlohmann::json manifest;
  nlohmann::json config;    ///< config.json as stored
  std::string trace_path;   ///< its trace.csv, read row by row where used
  std::string kind;         ///< manifest kind: robot, robot-dry-run, sweep (wabench run), ...
  std::string runner_stop;  ///< manifest stop_reason of a robot run, else empty
  std::vector<Observation> observed;  ///< as `wabench metrics --observed` stored them
};

/// Reads dir (config::ConfigError naming the folder and what is missing or malformed).
RecordedRun read_recorded_run(const std::string& dir);

/// What completing a folder found besides its metrics.
struct CompletionNotes {
  std::vector<std::string> replaced;  ///< "layer 0: balanced replaced by toppled"
  trace::TraceGaps gaps;              ///< the trace's timestamp gaps
};

/// `wabench metrics RUN`: computes the metrics of the folder's trace and writes trials.csv and
/// summary.json into it. The observations given are added to the manifest's; one for a layer
/// already observed replaces it (notes->replaced says so). Refused while the runner still
/// writes the folder.
TrialResult complete_run_folder(const std::string& dir, const std::vector<Observation>& observed,
                                CompletionNotes* notes = nullptr);

/// `wabench metrics TRACE --config C --out DIR`: a new run folder (kind "trace") from any trace.
TrialResult run_folder_from_trace(const std::string& trace_path, const std::string& config_path,
                                  const std::string& out_dir,
                                  const std::vector<Observation>& observed);

/// `wabench replay RUN [--set ...] [--out DIR]`; with out_dir, a run folder (kind "replay") of
/// the replay: config.json, manifest.json, trace.csv, trials.csv, summary.json.
ReplayResult replay_run_folder(const std::string& dir, const std::vector<ReplaySetting>& settings,
                               const std::string& out_dir);

/// `wabench twin RUN [--out DIR]`: checks the run, then runs the twin into out_dir (a run folder
/// of kind "twin" with its trace, trials.csv, summary.json and twin.json) and compares. A
/// failure leaves no folder behind. `out_option` names out_dir in errors ("--out", or how the
/// default was chosen).
TwinReport twin_run_folder(const std::string& dir, const std::string& out_dir,
                           const std::string& out_option = "--out");

/// A sweep config of recorded runs: {"replay_runs": [run folders, relative to the config's
/// folder], "axes": [controller.* axes as in any sweep], "description": "..."}.
bool is_replay_sweep(const nlohmann::json& config);

/// Runs a replay sweep into an ordinary sweep folder (one trial per run folder and cell; the
/// trial's metrics are the variant's). options as for run_sweep.
SweepReport run_replay_sweep(const nlohmann::json& config, const std::string& base_dir,
                             const SweepOptions& options);

}  // namespace wabench::harness
