#pragma once
/// A trial's config: the scene (Bullet world), the controller, the sensor model and the trial's
/// own settings, as one JSON document:
///   { "description": "...", "scene": {...}, "controller": {...}, "sensor": {...},
///     "trial": {...}, "runner": {...}, "twin": {...} }
/// Every key has a default; unknown keys are errors naming their path. "runner" is read by
/// ur5e_rtde_runner and only checked to be an object here; "twin" by `wabench twin`.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "controller/params.hpp"
#include "harness/sensor/sensor_model.hpp"
#include "harness/world/world_params.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::harness {

/// One object of a (stacking) trial: what differs from the scene's payload.
struct LayerObject {
  double mass_kg = 1.0;
  Eigen::Vector3d com_offset_block_m = Eigen::Vector3d::Zero();  ///< CoM minus centre, block axes
  double grasp_point_m = 0.0;  ///< where along the block the TCP grips, from the centre [m]
};

struct TrialParams {
  std::uint64_t seed = 1;          ///< sensor-noise seed (a sweep derives one per trial)
  double max_time_s = 90.0;        ///< task time limit: beyond it the trial times out
  double settle_time_s = 2.0;      ///< physics after the task, before the balance verdict
  int command_latency_cycles = 0;  ///< controller output reaches the robot this many cycles late
  /// Objects for the layers; empty: every layer uses scene.payload.
  std::vector<LayerObject> objects;

  /// Each field's rule (std::invalid_argument naming trial.<key>).
  void validate() const;
};

/// What `wabench twin` lets a recorded run and its simulated twin differ by, row by row (per
/// phase on phase-normalized time; the estimates; the placement metrics).
struct TwinTolerances {
  double duration_s = 0.5;      ///< phase duration, or duration_share of the run's, if larger
  double duration_share = 0.2;  ///< [0, 1]
  double force_mean_N = 1.2;    ///< mean of a component of the conditioned force f
  double force_rms_N = 1.5;     ///< rms difference of a component of f
  /// The same in the phases where the fingers act on a payload touching the table or the
  /// support (grasp, release): their contact forces follow sub-millimetre height differences.
  double contact_force_mean_N = 3.0;
  double contact_force_rms_N = 4.5;
  double torque_mean_Nm = 0.1;  ///< mean of a component of the torque about the TCP
  double torque_rms_Nm = 0.2;   ///< rms difference of a component of that torque
  double tcp_rms_m = 0.008;     ///< rms distance of the TCP paths
  double mass_kg = 0.05;        ///< locked mass estimate
  double com_m = 0.005;         ///< CoM estimate handed to eq. 17, per horizontal axis
  double placement_m = 0.003;   ///< placement metrics (release point errors, sag, CoM to line)

  void validate() const;
};

struct TwinParams {
  TwinTolerances tolerances;
  void validate() const { tolerances.validate(); }
};

struct TrialConfig {
  std::string description;
  WorldParams scene = WorldParams::defaults();
  controller::ControllerParams controller;
  SensorParams sensor;
  TrialParams trial;
  nlohmann::json runner = nlohmann::json::object();
  TwinParams twin;
};

/// Reads a trial config strictly (ConfigError naming the path), validates every part.
TrialConfig trial_config_from_json(const nlohmann::json& j);
/// Every field, defaults included (the resolved config written to config.json), except the
/// scene's grip force and start position, which are the controller's.
nlohmann::json to_json(const TrialConfig& config);
/// to_json(trial_config_from_json(j)): the resolved form of a config, for sweeps.
nlohmann::json resolve_trial_config(const nlohmann::json& j);

/// How a sweep treats the keys a trial config accepts beyond the fields of its resolved form
/// (wabench's sweep target, harness::SweepTarget, is built from these).
struct TrialConfigPaths {
  /// Keys that are no field but can be grid axes: "sensor.preset" (the base's other sensor keys
  /// stay applied over each swept preset).
  std::vector<std::string> presets;
  /// (path, why and what to sweep instead): keys no axis can set - the scene's grip force and
  /// start position (the controller's), description, schema_version, runner.
  std::vector<std::pair<std::string, std::string>> refused;
  /// (path, hint) for paths the base does not have: trial.objects[i] beyond the base's list.
  std::vector<std::pair<std::string, std::string>> missing_hints;
};
const TrialConfigPaths& trial_config_paths();

// Field lists with their rules (found by ADL).
template <typename V>
void visit(V& v, LayerObject& p) {
  v("mass_kg", p.mass_kg, fields::kPositive);
  v("com_offset_block_m", p.com_offset_block_m);
  v("grasp_point_m", p.grasp_point_m);
}
template <typename V>
void visit(V& v, TrialParams& p) {
  v("seed", p.seed);
  v("max_time_s", p.max_time_s, fields::kPositive);
  v("settle_time_s", p.settle_time_s, fields::kNonNegative);
  v("command_latency_cycles", p.command_latency_cycles, fields::range(0, 50, "0-50 cycles"));
  v("objects", p.objects);
}

template <typename V>
void visit(V& v, TwinTolerances& p) {
  v("duration_s", p.duration_s, fields::kNonNegative);
  v("duration_share", p.duration_share, fields::range(0.0, 1.0, "0-1"));
  v("force_mean_N", p.force_mean_N, fields::kNonNegative);
  v("force_rms_N", p.force_rms_N, fields::kNonNegative);
  v("contact_force_mean_N", p.contact_force_mean_N, fields::kNonNegative);
  v("contact_force_rms_N", p.contact_force_rms_N, fields::kNonNegative);
  v("torque_mean_Nm", p.torque_mean_Nm, fields::kNonNegative);
  v("torque_rms_Nm", p.torque_rms_Nm, fields::kNonNegative);
  v("tcp_rms_m", p.tcp_rms_m, fields::kNonNegative);
  v("mass_kg", p.mass_kg, fields::kNonNegative);
  v("com_m", p.com_m, fields::kNonNegative);
  v("placement_m", p.placement_m, fields::kNonNegative);
}
template <typename V>
void visit(V& v, TwinParams& p) {
  v("tolerances", p.tolerances);
}

}  // namespace wabench::harness
