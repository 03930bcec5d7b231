#pragma once
// Contact mode: the kinematic arm's membership in the Bullet world.
//
// In ArmMode::kKinematic the arm multibody is out of the Bullet world unless a payload's
// bounding box comes within kArmWakeGap (5 cm) of one of the arm's colliders that payloads can
// touch. Out of it, Bullet spends nothing on the arm (articulated-body pass, integration,
// collider update); the servo poses its colliders. It is in whenever a payload is near, so every
// contact with it is solved with a multibody Bullet has just stepped.
//
// What it leaves out: contacts of the arm's links with anything but payloads (the table and bar
// do not collide with a kinematic arm anyway). There is no key to turn it off on its own: it
// only exists in ArmMode::kKinematic (WorldParams::arm_mode kMultibody keeps the arm, with its
// motors, in the world always).

#include "world_state.hpp"

namespace wabench::harness::detail {

// Puts the arm in the Bullet world or takes it out (called after the arm's pose for the step is
// set).
void update_arm_membership(WorldState& m);

}  // namespace wabench::harness::detail
