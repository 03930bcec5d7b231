#include "controller/params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "controller/number_text.hpp"

namespace wabench::controller {
namespace {

[[noreturn]] void reject(const std::string& field, double value, const char* expected) {
  throw std::invalid_argument("invalid controller parameter " + field + " = " + number_text(value) +
                              ": expected " + expected);
}

void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) reject(field, v, "a finite number");
}
void positive(const std::string& field, double v) {
  if (!std::isfinite(v) || v <= 0.0) reject(field, v, "a finite number > 0");
}
void non_negative(const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0) reject(field, v, "a finite number >= 0");
}
void in_range(const std::string& field, double v, double lo, double hi, const char* expected) {
  if (!std::isfinite(v) || v < lo || v > hi) reject(field, v, expected);
}

template <typename Check>
void each(const std::string& field, const Vec3& v, Check check) {
  for (int i = 0; i < 3; ++i) check(field + "[" + std::to_string(i) + "]", v[i]);
}

}  // namespace

Vec3 AdmittanceParams::damping() const {
  if (damping_N_s_per_m) return *damping_N_s_per_m;
  return 2.0 * damping_ratio.cwiseProduct((mass_kg.cwiseProduct(stiffness_N_per_m)).cwiseSqrt());
}

void ControllerParams::validate() const {
  const auto& a = admittance;
  each("admittance.mass_kg", a.mass_kg, positive);
  each("admittance.stiffness_N_per_m", a.stiffness_N_per_m, positive);
  each("admittance.damping_ratio", a.damping_ratio, positive);
  if (a.damping_N_s_per_m) each("admittance.damping_N_s_per_m", *a.damping_N_s_per_m, positive);
  positive("admittance.max_speed_m_per_s", a.max_speed_m_per_s);
  positive("admittance.max_accel_m_per_s2", a.max_accel_m_per_s2);

  positive("orientation.gain_per_s", orientation.gain_per_s);
  positive("orientation.max_angular_speed_rad_per_s", orientation.max_angular_speed_rad_per_s);

  each("tool.tcp_offset_m", tool.tcp_offset_m, finite);
  each("tool.tcp_rotvec_rad", tool.tcp_rotvec_rad, finite);
  each("tool.sensor_offset_m", tool.sensor_offset_m, finite);
  each("tool.sensor_rotvec_rad", tool.sensor_rotvec_rad, finite);
  non_negative("tool.mass_kg", tool.mass_kg);
  each("tool.com_sensor_m", tool.com_sensor_m, finite);

  const auto& c = conditioning;
  const double nyquist_Hz = 0.5 / safety.nominal_period_s;
  positive("safety.nominal_period_s", safety.nominal_period_s);
  in_range("conditioning.filter_cutoff_Hz", c.filter_cutoff_Hz, 1e-3, 0.45 * nyquist_Hz,
           "a cut-off in (0, 0.45 x Nyquist of safety.nominal_period_s]");
  positive("conditioning.tare_window_s", c.tare_window_s);
  non_negative("conditioning.drift_tracking_time_constant_s", c.drift_tracking_time_constant_s);
  positive("conditioning.still_speed_m_per_s", c.still_speed_m_per_s);
  each("conditioning.gravity_base_m_per_s2", c.gravity_base_m_per_s2, finite);
  if (c.gravity_base_m_per_s2.norm() < 1.0)
    reject("conditioning.gravity_base_m_per_s2 (norm)", c.gravity_base_m_per_s2.norm(),
           "a gravity vector of at least 1 m/s^2");

  non_negative("mass.delay_s", mass.delay_s);
  positive("mass.window_s", mass.window_s);
  positive("mass.min_specific_force_m_per_s2", mass.min_specific_force_m_per_s2);
  non_negative("mass.compensation_ramp_s", mass.compensation_ramp_s);

  non_negative("com.delay_s", com.delay_s);
  positive("com.window_s", com.window_s);
  non_negative("com.min_force_N", com.min_force_N);
  positive("com.torque_noise_std_Nm", com.torque_noise_std_Nm);
  positive("com.max_std_m", com.max_std_m);
  positive("com.filter_time_constant_s", com.filter_time_constant_s);

  if (placement.layers < 1 || placement.layers > 100)
    reject("placement.layers", placement.layers, "an integer in [1, 100]");
  non_negative("placement.layer_height_m", placement.layer_height_m);
  non_negative("placement.max_correction_m", placement.max_correction_m);

  in_range("gripper.grip_force_N", gripper.grip_force_N, 10.0, 125.0, "10-125 N (2F-140 range)");
  in_range("gripper.finger_speed_m_per_s", gripper.finger_speed_m_per_s, 1e-3, 0.25,
           "0.001-0.25 m/s");
  positive("gripper.grasp_timeout_s", gripper.grasp_timeout_s);
  non_negative("gripper.grasp_settle_s", gripper.grasp_settle_s);
  positive("gripper.release_timeout_s", gripper.release_timeout_s);
  non_negative("gripper.release_settle_s", gripper.release_settle_s);

  const auto& w = task.waypoints;
  each("task.waypoints.start_m", w.start_m, finite);
  each("task.waypoints.approach_m", w.approach_m, finite);
  each("task.waypoints.grasp_m", w.grasp_m, finite);
  each("task.waypoints.measurement_m", w.measurement_m, finite);
  each("task.waypoints.pre_place_m", w.pre_place_m, finite);
  each("task.waypoints.place_m", w.place_m, finite);
  each("task.waypoints.retreat_m", w.retreat_m, finite);
  positive("task.via_tolerance_m", task.via_tolerance_m);
  positive("task.fine_tolerance_m", task.fine_tolerance_m);
  positive("task.settle_speed_m_per_s", task.settle_speed_m_per_s);
  positive("task.settle_time_s", task.settle_time_s);
  positive("task.segment_timeout_s", task.segment_timeout_s);
  non_negative("task.retreat_lift_m", task.retreat_lift_m);
  in_range("task.payload_lost_fraction", task.payload_lost_fraction, 0.0, 1.0, "a share in [0, 1]");
  positive("task.contact_force_N", task.contact_force_N);
  non_negative("task.contact_time_s", task.contact_time_s);

  if (!(safety.max_period_s > safety.nominal_period_s))
    reject("safety.max_period_s", safety.max_period_s, "a period > safety.nominal_period_s");
  positive("safety.max_external_force_N", safety.max_external_force_N);
  non_negative("safety.tracking_gain_per_s", safety.tracking_gain_per_s);
  positive("safety.speedl_accel_m_per_s2", safety.speedl_accel_m_per_s2);
}

}  // namespace wabench::controller
