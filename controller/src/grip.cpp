#include "controller/grip.hpp"

#include <cmath>

namespace wabench::controller {

double grip_force_for_load(double weight_N, double torque_h_Nm, const GripperParams& gripper,
                           double accel_max_m_per_s2, double gravity_m_per_s2) {
  const double inertial = 1.0 + accel_max_m_per_s2 / gravity_m_per_s2;
  const double load_N = std::hypot(weight_N, torque_h_Nm / gripper.pad_radius_m);
  return gripper.grip_margin * inertial * load_N / (2.0 * gripper.pad_friction);
}

}  // namespace wabench::controller
