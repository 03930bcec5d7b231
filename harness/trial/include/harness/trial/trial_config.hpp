#pragma once
/// A trial's config: the scene (Bullet world), the controller, the sensor model and the trial's
/// own settings, as one JSON document:
///   { "description": "...", "scene": {...}, "controller": {...}, "sensor": {...},
///     "trial": {...}, "runner": {...} }
/// Every key has a default; unknown keys are errors naming their path. "runner" is read by
/// ur5e_rtde_runner and only checked to be an object here.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "controller/params.hpp"
#include "harness/sensor_model.hpp"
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

struct TrialConfig {
  std::string description;
  WorldParams scene = WorldParams::defaults();
  controller::ControllerParams controller;
  SensorParams sensor;
  TrialParams trial;
  nlohmann::json runner = nlohmann::json::object();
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

}  // namespace wabench::harness
