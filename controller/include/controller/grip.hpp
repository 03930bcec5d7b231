#pragma once
/// The grip force a measured load asks for (controller.gripper.grip_rule measured_load).
///
/// Two pads each pressing with F hold, by friction mu, a tangential force and a torque about the
/// closing axis inside the limit surface (f / (mu 2F))^2 + (tau / (mu 2F rho))^2 <= 1 (rho the
/// pad's mean contact radius). The load of a payload of weight W whose CoM sits r_h off the
/// grasp horizontally is W and tau_h = W r_h, both scaled by (1 + a / g) when the tool
/// accelerates at a; the force that holds margin times the largest of these is
///   F = margin (1 + a_max / g) sqrt(W^2 + (tau_h / rho)^2) / (2 mu).
/// The horizontal torque is taken whole as torque about the closing axis (its part about the
/// other horizontal axis is held by the pads' normal forces, not by friction): the rule errs on
/// the safe side when the offset is not along the jaws.

#include "controller/params.hpp"

namespace wabench::controller {

/// F [N] for weight W [N] and horizontal torque about the grasp tau_h [N m] (see the file
/// comment); accel_max_m_per_s2 the tool's largest acceleration, gravity_m_per_s2 |g|.
double grip_force_for_load(double weight_N, double torque_h_Nm, const GripperParams& gripper,
                           double accel_max_m_per_s2, double gravity_m_per_s2);

}  // namespace wabench::controller
