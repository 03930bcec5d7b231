#pragma once
/// The trial metrics of a recorded trace, with the same code as a simulated trial
/// (harness::TrialMetrics). A simulated trace carries its truth; a robot trace has none, so the
/// config's `scene` (the set-up as the user measured it: payload size, mass and CoM offset,
/// where it rests on the table, the support) stands in for it, as the simulation builds it: the
/// block rests at `payload.table_position_base_m` with its axes along the base's, the fingers
/// grip it where the TCP was when they closed (the end of the grasp phase), and from then on it
/// turns and moves with the TCP. It counts as held in the phases the controller carries it. The
/// balance verdict does not exist on a robot: it is what the user observed (`--observed
/// LAYER=balanced|toppled`), or unknown. A payload creeping in the grasp is not in this truth
/// (the controller's own slip verdict and tilt estimate are).

#include <optional>
#include <string>
#include <vector>

#include "harness/trial/trial.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {

/// A placement verdict seen on the robot: layer n balanced or toppled.
struct Observation {
  int layer = 0;
  bool balanced = false;
};

/// Parses "LAYER=balanced|toppled" (config::ConfigError naming the text otherwise).
Observation parse_observation(const std::string& text);

/// The truth a robot trace implies from the scene, row by row (rows in order).
class SceneTruth {
 public:
  explicit SceneTruth(const TrialConfig& config);
  trace::TraceTruth next(const controller::ControllerInput& in,
                         const controller::ControllerDiagnostics& d);

 private:
  const TrialConfig& config_;
  int layer_ = -1;
  double mass_kg_ = 0.0;
  Eigen::Vector3d com_rest_base_ = Eigen::Vector3d::Zero();  ///< CoM on the table
  Eigen::Vector3d r_tool_ = Eigen::Vector3d::Zero();         ///< CoM from the TCP, tool axes
  bool gripped_ = false;
};

/// The metrics of a trace's rows, added in order: metrics_from_trace reads them from a file,
/// a replay adds its own as it makes them.
class TraceMetrics {
 public:
  /// Observations name layers of the config (ConfigError otherwise).
  TraceMetrics(const TrialConfig& config, const std::vector<Observation>& observed);
  /// One row; truth none for a robot trace (the scene stands in, from the first row on).
  void add(const controller::ControllerInput& in, const controller::ControllerOutput& out,
           const std::optional<trace::TraceTruth>& truth);
  /// The metrics and status after the last row (see metrics_from_trace for runner_stop).
  TrialResult finish(const std::string& runner_stop);

 private:
  std::vector<Observation> observed_;
  TrialMetrics metrics_;
  SceneTruth scene_;
  controller::ControllerOutput last_;
  long rows_ = 0;
  bool has_truth_ = false;
};

/// Metrics and status of a recorded trace. `runner_stop` is the runner's stop reason (manifest
/// stop_reason) for a robot run, empty otherwise: a run the runner stopped short of done or a
/// controller fault has status `stopped:<reason>`. Observations name layers of the config
/// (ConfigError otherwise). Where the trace has no truth, slip_rotation_deg and
/// slip_translation_m are unknown. Reads the trace from its next row to the end, one row at a
/// time (a bad row throws std::invalid_argument naming its line).
TrialResult metrics_from_trace(trace::TraceReader& trace, const TrialConfig& config,
                               const std::vector<Observation>& observed,
                               const std::string& runner_stop = "");

/// Writes trials.csv (one row, the columns of `wabench run` for the config's layers) and
/// summary.json into dir.
void write_trial_files(const std::string& dir, const TrialResult& result, std::uint64_t seed,
                       int layers);

}  // namespace wabench::harness
