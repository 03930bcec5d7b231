#pragma once
// The step pipeline's wrench stage, after the solve. The wrist F/T reading is what the bodies
// beyond the sensor (gripper body, pads and whatever touches them) exert ON the robot, from the
// physics: the rate of momentum change of those bodies (Newton-Euler over the step) minus
// gravity minus the contact impulses on them (lever arm at the object-side contact point), plus
// the rigidly carried payload's load (rigid_grasp.hpp); sensor axes, torque about the sensor
// origin at the start of the step. The accelerometer is the specific force a - g of the sensor
// origin, a material point of the flange. Also the pads' normal forces (ground truth).

#include "world_state.hpp"

namespace wabench::harness::detail {

// Sets WorldState::sensor (wrench, specific force, pad normal forces) for the step just solved.
void update_wrench(WorldState& m, const WorldParams& params, double dt_s);

}  // namespace wabench::harness::detail
