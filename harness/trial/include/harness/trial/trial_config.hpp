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

// Field lists for the JSON form (found by ADL).
template <typename V>
void visit(V& v, PayloadSpec& p) {
  v("size_m", p.size_m);
  v("mass_kg", p.mass_kg);
  v("com_offset_block_m", p.com_offset_block_m);
  v("grasp_point_m", p.grasp_point_m);
  v("table_position_base_m", p.table_position_base_m);
}
template <typename V>
void visit(V& v, WorldParams& p) {
  v("arm_mode", p.arm_mode);
  v("physics_dt_s", p.physics_dt_s);
  v("solver_iterations", p.solver_iterations);
  v("articulated_warm_starting", p.articulated_warm_starting);
  v("gravity_m_per_s2", p.gravity_m_per_s2);
  v("pad_contact_stiffness_N_per_m", p.pad_contact_stiffness_N_per_m);
  v("pad_contact_damping_N_s_per_m", p.pad_contact_damping_N_s_per_m);
  v("pad_footprint_scale", p.pad_footprint_scale);
  v("pad_friction", p.pad_friction);
  v("creep_rate_gain_rad_per_s", p.creep_rate_gain_rad_per_s);
  v("creep_onset_load_ratio", p.creep_onset_load_ratio);
  v("creep_max_rate_rad_per_s", p.creep_max_rate_rad_per_s);
  v("table_friction", p.table_friction);
  v("joint_speed_max_rad_s", p.joint_speed_max_rad_s);
  v("joint_accel_max_rad_s2", p.joint_accel_max_rad_s2);
  v("dls_damping", p.dls_damping);
  v("start_tcp_position_base_m", p.start_tcp_position_base_m);
  v("start_tcp_rotvec_base_rad", p.start_tcp_rotvec_base_rad);
  v("grip_force_N", p.grip_force_N);
  v("finger_speed_m_per_s", p.finger_speed_m_per_s);
  v("table_top_z_m", p.table_top_z_m);
  v("table_center_xy_base_m", p.table_center_xy_base_m);
  v("table_size_xy_m", p.table_size_xy_m);
  v("table_thickness_m", p.table_thickness_m);
  v("bar_enabled", p.bar_enabled);
  v("bar_center_xy_base_m", p.bar_center_xy_base_m);
  v("bar_width_m", p.bar_width_m);
  v("bar_length_m", p.bar_length_m);
  v("bar_top_z_m", p.bar_top_z_m);
  v("payload", p.payload);
}
template <typename V>
void visit(V& v, LayerObject& p) {
  v("mass_kg", p.mass_kg);
  v("com_offset_block_m", p.com_offset_block_m);
  v("grasp_point_m", p.grasp_point_m);
}
inline const std::array<config::EnumName<ArmMode>, 2>& enum_table(ArmMode) {
  static const std::array<config::EnumName<ArmMode>, 2> t{
      {{ArmMode::kMultibody, "multibody"}, {ArmMode::kKinematic, "kinematic"}}};
  return t;
}

}  // namespace wabench::harness
