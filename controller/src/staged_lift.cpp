// The staged lift (controller.gripper.grip_rule measured_load, controller/grip.hpp): the load
// measured just clear of the support, the grip force set from it, and the set-down for want of
// grip.
#include <algorithm>
#include <cmath>

#include "controller/controller.hpp"

namespace wabench::controller {

// The staged lift's load window: the payload held still just clear of the support, its weight
// and horizontal torque averaged and its mass (eq. 8, s = -g) locked, a second earlier and less
// drifted than the lift's mass window, which this path skips; then the grip force for that load
// (raised and given regrip_settle_s) and the lift's slip check with that mass. A load above the
// gripper's maximum, or a payload that moved in the grasp as it was lifted, is set back down.
void WrenchAwareController::load_check_step(const ConditionedWrench& cw, const Vec3& force_residual,
                                            double dt) {
  const GripperParams& grip = params_.gripper;
  slip_.record_lift(cw.f_base, cw.specific_force_base, dt);
  if (!segment_.load_measured) {
    add_mass_sample(cw);  // eq. 8 on the still payload: s = -g
    segment_.load_f_sum += cw.f_base;
    segment_.load_tau_sum += cw.tau_tcp_base;
    ++segment_.load_samples;
    segment_.load_s += dt;
    if (segment_.load_s < grip.load_window_s) return;
    segment_.load_measured = true;
    const Vec3 up = up_unit();
    const double g = params_.conditioning.gravity_base_m_per_s2.norm();
    const Vec3 f = segment_.load_f_sum / segment_.load_samples;
    const Vec3 tau = segment_.load_tau_sum / segment_.load_samples;
    const double weight_N = std::max(0.0, -f.dot(up));
    grip_.load_weight_N = weight_N;
    grip_.load_torque_Nm = normal_part(tau, up).norm();
    SlipMonitor::Sample lift = slip_sample(cw, force_residual, dt);
    lift.mass_kg = weight_N / g;
    lift.force_residual = cw.f_base + lift.mass_kg * cw.specific_force_base;
    const bool slipped = slip_.lift_slipped(lift);
    if (!lock_mass()) return;
    const double before_N = grip_.force_N;
    if (!grip_for_load(weight_N, grip_.load_torque_Nm)) return;
    if (slipped) {
      // It moved in the grasp as its weight came on: the grip did not hold it, whatever the
      // measured load asks for now. Set it down rather than hold it up.
      warnings_ |= warning::kPayloadSlipping;
      begin_set_down();
      return;
    }
    // A raised force is given regrip_settle_s to take hold; an unchanged one goes on at once.
    segment_.regrip_s = grip_.force_N > before_N ? 0.0 : grip.regrip_settle_s;
  }
  if (segment_.regrip_s >= grip.regrip_settle_s) {
    enter(Phase::kComWindow);
    return;
  }
  segment_.regrip_s += dt;
}

bool WrenchAwareController::grip_for_load(double weight_N, double torque_h_Nm) {
  const GripperParams& grip = params_.gripper;
  // The load's largest inertial share: the admittance's acceleration limit in transport, in any
  // direction, taken as vertical (1 + a / g); or the CoM and check windows' horizontal
  // excitation, fed forward past that limit, which turns the apparent gravity and grows it by
  // sqrt(1 + (a / g)^2) (a CoM h below the closing axis adds m a h, which this leaves out).
  const double g = params_.conditioning.gravity_base_m_per_s2.norm();
  const double excitation_share = std::hypot(1.0, params_.com.excitation_accel_m_per_s2 / g) - 1.0;
  const double accel_m_per_s2 =
      std::max(params_.admittance.max_accel_m_per_s2, g * excitation_share);
  const double required_N = grip_force_for_load(weight_N, torque_h_Nm, grip, accel_m_per_s2, g);
  grip_.required_force_N = required_N;
  if (required_N > grip.max_grip_force_N) {
    begin_set_down();
    return false;
  }
  grip_.force_N = std::max(grip_.force_N, required_N);
  return true;
}

// Just clear of the support (the staged lift) straight down; from anywhere else over the pick
// point first.
void WrenchAwareController::begin_set_down() {
  stopping_ = true;
  warnings_ |= warning::kGripInsufficient;
  enter(phase_ == Phase::kLoadCheck ? Phase::kSetDown : Phase::kSetDownAbove);
}

}  // namespace wabench::controller
