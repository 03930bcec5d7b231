#pragma once
// The step pipeline's servos, run at the start of every physics step.
//
// Arm (UR speedl): the commanded twist ramps toward the speedl target at the given acceleration,
// damped least squares on the TCP Jacobian at the joint setpoint gives joint speeds, which are
// limited in acceleration and speed (uniform scaling keeps the direction), and the setpoint is
// integrated. In ArmMode::kMultibody joint motors aim at it; in ArmMode::kKinematic the arm's
// links are put on it (and the split gripper's base carried along with wrist 3).
//
// Gripper: the pad setpoint travels at the finger speed toward open or closed; the pads' motors
// follow it and saturate at the grip force when the pads are blocked (held where they stopped
// while the grasp is carried rigidly, rigid_grasp.hpp).

#include "world_state.hpp"

namespace wabench::harness::detail {

void arm_servo_step(WorldState& m, const WorldParams& params, double dt_s);
void gripper_servo_step(WorldState& m, const WorldParams& params, double dt_s);
// Split kinematic gripper: its base follows wrist 3 (pose and velocity), from arm's kinematics;
// a rigidly carried payload with it.
void place_split_gripper(WorldState& m);

}  // namespace wabench::harness::detail
