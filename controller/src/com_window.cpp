// The CoM window's joint estimate (controller.com.torque_bias estimated, mass.motion_refine):
// the mass its force bias is formed with, the torque bias's prior and the noise that drifts
// within the window.
#include <algorithm>
#include <cmath>

#include "controller/controller.hpp"

namespace wabench::controller {

bool WrenchAwareController::joint_torque_bias() const {
  return params_.com.uncertainty == ComUncertainty::kCalibrated &&
         params_.com.torque_bias == ComTorqueBias::kEstimated;
}

// The lift's mass and, with mass.motion_refine, the window's motion mass, by their variances.
WrenchAwareController::WindowMass WrenchAwareController::window_mass() const {
  WindowMass w{mass_.mass_kg, mass_std_kg_};
  if (!params_.mass.motion_refine) return w;
  const ComAccumulator::MotionMass mm = com_accumulator_.motion_mass(up_unit());
  if (!mm.valid || !(mass_std_kg_ > 0.0)) return w;
  const SensorNoiseParams& sn = sensor_check_.effective();
  // White force noise, and the accelerometer's through the inertial force of the tool (its
  // removal) and of the payload (the regressor): (m_tool + m) n_a.
  const double inertial_N = (params_.tool.mass_kg + mass_.mass_kg) * sn.accel_noise_std_m_per_s2;
  const double white_var = sn.force_noise_std_N * sn.force_noise_std_N + inertial_N * inertial_N;
  const double drift_var = sn.force_drift_N_per_sqrt_s * sn.force_drift_N_per_sqrt_s;
  // The residual's variance on the filtered samples the noise explains (a larger one widens).
  const double expected_var =
      white_var / filter_correlation_ + drift_var * com_window_length_s() / 6.0;
  const double widen =
      expected_var > 0.0 ? std::max(1.0, mm.noise_std_N * mm.noise_std_N / expected_var) : 1.0;
  // The drift within the window, projected on the excitation exactly (MotionMass::walk).
  const double info = mm.information_m2_per_s4;
  const double motion_var = widen * white_var / info + drift_var * params_.safety.nominal_period_s *
                                                           mm.walk_m2_per_s4 / (info * info);
  if (!(motion_var > 0.0)) return w;
  const double lift_var = mass_std_kg_ * mass_std_kg_;
  const double var = 1.0 / (1.0 / lift_var + 1.0 / motion_var);
  w.mass_kg = var * (mass_.mass_kg / lift_var + mm.mass_kg / motion_var);
  w.std_kg = std::sqrt(var);
  return w;
}

// Eqs. 14-16 over the window so far, with the window's mass for the force bias.
ComSolution WrenchAwareController::solve_window() const {
  const ComParams& cp = params_.com;
  const WindowMass wm = window_mass();
  ComNormalEquations system =
      cp.remove_force_drift
          ? com_accumulator_.normal_equations_without(window_force_bias(wm.mass_kg))
          : com_accumulator_.normal_equations(false);
  if (cp.remove_force_error)
    remove_force_error(system, force_error_scatter(wm.mass_kg), com_accumulator_.mean_lever());
  if (!joint_torque_bias()) return solve_com(system, com_noise_model(), cp.max_std_m);
  const SensorNoiseParams& sn = sensor_check_.effective();
  const ComNoiseModel noise = com_noise_model();
  ComBiasModel model;
  const Vec3 mass_torque = com_.r_m.cross(com_accumulator_.mean_specific_force());
  model.torque_bias_cov_Nm2 =
      noise.torque_bias_std_Nm * noise.torque_bias_std_Nm * Mat3::Identity() +
      wm.std_kg * wm.std_kg * mass_torque * mass_torque.transpose();
  const double equivalent_s = drift_white_equivalent_s();
  const double tau_white = sn.torque_noise_std_Nm * sn.torque_noise_std_Nm;
  const double tau_drift = sn.torque_drift_Nm_per_sqrt_s * sn.torque_drift_Nm_per_sqrt_s;
  const double f_white = sn.force_noise_std_N * sn.force_noise_std_N;
  const double f_drift = sn.force_drift_N_per_sqrt_s * sn.force_drift_N_per_sqrt_s;
  model.torque_noise_std_Nm = std::sqrt(tau_white + tau_drift * equivalent_s);
  model.force_noise_std_N = std::sqrt(f_white + f_drift * equivalent_s);
  model.com_from_sensor_m = com_.r_m + com_accumulator_.mean_lever();
  // The tool's CoM from the sensor, base axes.
  const Vec6 pose = (Vec6() << p_tcp_, rotvec_from_rotation(R_actual_)).finished();
  const Vec3 tool_com = tool_frames(pose, params_.tool).R_base_sensor * params_.tool.com_sensor_m;
  model.inertial_noise_std_N = params_.tool.mass_kg * sn.accel_noise_std_m_per_s2;
  model.inertial_arm_m = model.com_from_sensor_m - tool_com;
  // Per component, a force noise acts through its arm a: |a|^2 2/3 on average.
  const double arm2 = 2.0 * model.com_from_sensor_m.squaredNorm() / 3.0;
  const double inertial_var = model.inertial_noise_std_N * model.inertial_noise_std_N * 2.0 *
                              model.inertial_arm_m.squaredNorm() / 3.0;
  model.expected_residual_var_Nm2 =
      (tau_white + f_white * arm2 + inertial_var) / filter_correlation_ +
      (tau_drift + f_drift * arm2) * com_window_length_s() / 6.0;
  return solve_com_with_torque_bias(system, model, cp.max_std_m);
}

// The CoM window's force bias mean(f + m s): for the window's mass m with mass.motion_refine,
// else as the samples formed it with m_hat.
Vec3 WrenchAwareController::window_force_bias(double mass_kg) const {
  return params_.mass.motion_refine ? com_accumulator_.force_bias(mass_kg)
                                    : com_accumulator_.force_bias();
}

// The regressor's error within the window: the residual's scatter, less what the residual
// carries and the force does not, the accelerometer's noise through the payload's inertial
// force (the force has it through the tool's only), at its filtered variance.
Mat3 WrenchAwareController::force_error_scatter(double mass_kg) const {
  const Mat3 scatter = com_accumulator_.residual_scatter(mass_kg);
  const SensorNoiseParams& sn = sensor_check_.effective();
  const double m_tool = params_.tool.mass_kg;
  const double extra = ((m_tool + mass_kg) * (m_tool + mass_kg) - m_tool * m_tool) *
                       sn.accel_noise_std_m_per_s2 * sn.accel_noise_std_m_per_s2 /
                       filter_correlation_ * com_accumulator_.count();
  return scatter - extra * Mat3::Identity();
}

double WrenchAwareController::com_window_length_s() const {
  return com_window_start_s_ >= 0.0 ? time_s_ - com_window_start_s_ : 0.0;
}

// A drift of rate q within the window acts on a regressor of angular frequency w (the
// excitation's) as white noise of variance q^2 / (w^2 dt) per sample: this is 1 / (w^2 dt) [s].
double WrenchAwareController::drift_white_equivalent_s() const {
  if (!(params_.com.excitation_accel_m_per_s2 > 0.0)) return 0.0;
  const double w = excitation_angular_frequency();
  return 1.0 / (w * w * params_.safety.nominal_period_s);
}

}  // namespace wabench::controller
