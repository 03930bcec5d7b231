#pragma once
/// JSON form of the controller's parameters, shared by wabench and the UR5e runner. The
/// control code never includes this: it sees only controller::ControllerParams.

#include <nlohmann/json.hpp>
#include <string>

#include "controller/params.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::config {

/// All parameters as JSON (every field, defaults included).
nlohmann::json to_json(const controller::ControllerParams& params);

/// Parameters from a JSON object: keys left out keep their defaults, unknown keys and bad values
/// are a ConfigError naming "<path>.<key>"; the result is validated (ConfigError likewise).
controller::ControllerParams controller_params_from_json(const nlohmann::json& j,
                                                         const std::string& path = "controller");

}  // namespace wabench::config

namespace wabench::controller {

// Field lists (ADL finds them from the struct types).
template <typename V>
void visit(V& v, AdmittanceParams& p) {
  v("mass_kg", p.mass_kg);
  v("stiffness_N_per_m", p.stiffness_N_per_m);
  v("damping_ratio", p.damping_ratio);
  v("damping_N_s_per_m", p.damping_N_s_per_m);
  v("max_speed_m_per_s", p.max_speed_m_per_s);
  v("max_accel_m_per_s2", p.max_accel_m_per_s2);
}
template <typename V>
void visit(V& v, OrientationParams& p) {
  v("gain_per_s", p.gain_per_s);
  v("max_angular_speed_rad_per_s", p.max_angular_speed_rad_per_s);
}
template <typename V>
void visit(V& v, ToolParams& p) {
  v("tcp_offset_m", p.tcp_offset_m);
  v("tcp_rotvec_rad", p.tcp_rotvec_rad);
  v("sensor_offset_m", p.sensor_offset_m);
  v("sensor_rotvec_rad", p.sensor_rotvec_rad);
  v("mass_kg", p.mass_kg);
  v("com_sensor_m", p.com_sensor_m);
  v("raw_wrench_frame", p.raw_wrench_frame);
}
template <typename V>
void visit(V& v, ConditioningParams& p) {
  v("filter_cutoff_Hz", p.filter_cutoff_Hz);
  v("tare_window_s", p.tare_window_s);
  v("still_speed_m_per_s", p.still_speed_m_per_s);
  v("acceleration_source", p.acceleration_source);
  v("gravity_base_m_per_s2", p.gravity_base_m_per_s2);
  v("drift_tracking_time_constant_s", p.drift_tracking_time_constant_s);
}
template <typename V>
void visit(V& v, MassParams& p) {
  v("method", p.method);
  v("delay_s", p.delay_s);
  v("window_s", p.window_s);
  v("min_specific_force_m_per_s2", p.min_specific_force_m_per_s2);
  v("compensation", p.compensation);
  v("compensation_ramp_s", p.compensation_ramp_s);
}
template <typename V>
void visit(V& v, ComParams& p) {
  v("delay_s", p.delay_s);
  v("window_s", p.window_s);
  v("min_force_N", p.min_force_N);
  v("torque_noise_std_Nm", p.torque_noise_std_Nm);
  v("max_std_m", p.max_std_m);
  v("filter_time_constant_s", p.filter_time_constant_s);
  v("placement_source", p.placement_source);
  v("remove_force_drift", p.remove_force_drift);
}
template <typename V>
void visit(V& v, PlacementParams& p) {
  v("correction", p.correction);
  v("layers", p.layers);
  v("layer_height_m", p.layer_height_m);
  v("max_correction_m", p.max_correction_m);
}
template <typename V>
void visit(V& v, Waypoints& p) {
  v("start_m", p.start_m);
  v("approach_m", p.approach_m);
  v("grasp_m", p.grasp_m);
  v("measurement_m", p.measurement_m);
  v("pre_place_m", p.pre_place_m);
  v("place_m", p.place_m);
  v("retreat_m", p.retreat_m);
}
template <typename V>
void visit(V& v, GripperParams& p) {
  v("grip_force_N", p.grip_force_N);
  v("finger_speed_m_per_s", p.finger_speed_m_per_s);
  v("grasp_timeout_s", p.grasp_timeout_s);
  v("grasp_settle_s", p.grasp_settle_s);
  v("release_timeout_s", p.release_timeout_s);
  v("release_settle_s", p.release_settle_s);
}
template <typename V>
void visit(V& v, TaskParams& p) {
  v("waypoints", p.waypoints);
  v("via_tolerance_m", p.via_tolerance_m);
  v("fine_tolerance_m", p.fine_tolerance_m);
  v("settle_speed_m_per_s", p.settle_speed_m_per_s);
  v("settle_time_s", p.settle_time_s);
  v("segment_timeout_s", p.segment_timeout_s);
  v("retreat_lift_m", p.retreat_lift_m);
  v("payload_lost_fraction", p.payload_lost_fraction);
  v("release_on_contact", p.release_on_contact);
  v("contact_force_N", p.contact_force_N);
  v("contact_time_s", p.contact_time_s);
}
template <typename V>
void visit(V& v, SafetyParams& p) {
  v("nominal_period_s", p.nominal_period_s);
  v("max_period_s", p.max_period_s);
  v("max_external_force_N", p.max_external_force_N);
  v("tracking_gain_per_s", p.tracking_gain_per_s);
  v("speedl_accel_m_per_s2", p.speedl_accel_m_per_s2);
}
template <typename V>
void visit(V& v, ControllerParams& p) {
  v("admittance", p.admittance);
  v("orientation", p.orientation);
  v("tool", p.tool);
  v("conditioning", p.conditioning);
  v("mass", p.mass);
  v("com", p.com);
  v("placement", p.placement);
  v("gripper", p.gripper);
  v("task", p.task);
  v("safety", p.safety);
}

inline const std::array<config::EnumName<AccelerationSource>, 2>& enum_table(AccelerationSource) {
  static const std::array<config::EnumName<AccelerationSource>, 2> t{
      {{AccelerationSource::kAccelerometer, "accelerometer"},
       {AccelerationSource::kTcpSpeedDerivative, "tcp_speed_derivative"}}};
  return t;
}
inline const std::array<config::EnumName<WrenchFrame>, 2>& enum_table(WrenchFrame) {
  static const std::array<config::EnumName<WrenchFrame>, 2> t{
      {{WrenchFrame::kSensor, "sensor"}, {WrenchFrame::kBase, "base"}}};
  return t;
}
inline const std::array<config::EnumName<MassMethod>, 2>& enum_table(MassMethod) {
  static const std::array<config::EnumName<MassMethod>, 2> t{
      {{MassMethod::kZAxis, "z_axis"}, {MassMethod::kLeastSquares, "least_squares"}}};
  return t;
}
inline const std::array<config::EnumName<ComEstimateSource>, 2>& enum_table(ComEstimateSource) {
  static const std::array<config::EnumName<ComEstimateSource>, 2> t{
      {{ComEstimateSource::kBatch, "batch"}, {ComEstimateSource::kFiltered, "filtered"}}};
  return t;
}

}  // namespace wabench::controller
