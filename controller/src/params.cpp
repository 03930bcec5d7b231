#include "controller/params.hpp"

#include "controller/number_text.hpp"

namespace wabench::controller {

Vec3 AdmittanceParams::damping() const {
  if (damping_N_s_per_m) return *damping_N_s_per_m;
  return 2.0 * damping_ratio.cwiseProduct((mass_kg.cwiseProduct(stiffness_N_per_m)).cwiseSqrt());
}

void ControllerParams::validate() const {
  fields::validate_fields(*this, "controller");
  // Checks relating two fields.
  const double nyquist_Hz = 0.5 / safety.nominal_period_s;
  if (conditioning.filter_cutoff_Hz > 0.45 * nyquist_Hz)
    fields::reject("controller.conditioning.filter_cutoff_Hz", conditioning.filter_cutoff_Hz,
                   "a cut-off in (0, 0.45 x Nyquist of controller.safety.nominal_period_s] = (0, " +
                       number_text(0.45 * nyquist_Hz) + "] Hz");
  if (conditioning.gravity_base_m_per_s2.norm() < 1.0)
    fields::reject("controller.conditioning.gravity_base_m_per_s2 (norm)",
                   conditioning.gravity_base_m_per_s2.norm(),
                   "a gravity vector of at least 1 m/s^2");
  if (com.excitation_accel_m_per_s2 > 0.0 && com.excitation_direction_base.norm() < 1e-6)
    fields::reject("controller.com.excitation_direction_base (norm)",
                   com.excitation_direction_base.norm(), "a non-zero direction");
  if (slip.creep_check == CreepCheck::kExcited && !(com.excitation_accel_m_per_s2 > 0.0))
    fields::reject("controller.com.excitation_accel_m_per_s2", com.excitation_accel_m_per_s2,
                   "an excitation > 0 m/s^2 with controller.slip.creep_check \"excited\" (its "
                   "r_z at the lock is the reference), or creep_check \"transport\"");
  if (com.remove_force_error && !com.remove_force_drift)
    fields::reject("controller.com.remove_force_error", "true",
                   "false unless controller.com.remove_force_drift is true (the error is taken "
                   "about the window's mean force bias)");
  if (com.target_std_m > 0.0 && com.max_window_s < com.window_s)
    fields::reject("controller.com.max_window_s", com.max_window_s,
                   "a cap >= controller.com.window_s = " + number_text(com.window_s) +
                       " s with controller.com.target_std_m > 0");
  if (gripper.grip_force_N > gripper.max_grip_force_N)
    fields::reject("controller.gripper.grip_force_N", gripper.grip_force_N,
                   "a force <= controller.gripper.max_grip_force_N = " +
                       number_text(gripper.max_grip_force_N) + " N");
  if (!(safety.max_period_s > safety.nominal_period_s))
    fields::reject(
        "controller.safety.max_period_s", safety.max_period_s,
        "a period > controller.safety.nominal_period_s = " + number_text(safety.nominal_period_s));
}

}  // namespace wabench::controller
