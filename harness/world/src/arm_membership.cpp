// The kinematic arm's membership in the Bullet world (arm_membership.hpp).
#include "arm_membership.hpp"

namespace wabench::harness::detail {
namespace {

// A kinematic arm link's collider this near a payload [m] puts the arm back in the Bullet world
// (at 1 m/s the arm moves 2 mm a step).
constexpr double kArmWakeGap = 0.05;

}  // namespace

void update_arm_membership(WorldState& m) {
  bool near = false;
  const btVector3 grow(kArmWakeGap, kArmWakeGap, kArmWakeGap);
  for (const Payload& p : m.payloads) {
    btVector3 lo, hi;
    p.body->getCollisionShape()->getAabb(p.body->getWorldTransform(), lo, hi);
    lo -= grow;
    hi += grow;
    for (const btMultiBodyLinkCollider* c : m.bodies.arm_colliders) {
      btVector3 c_lo, c_hi;
      c->getCollisionShape()->getAabb(c->getWorldTransform(), c_lo, c_hi);
      near = near || TestAabbAgainstAabb2(lo, hi, c_lo, c_hi);
    }
  }
  if (near == m.bodies.arm_in_world) return;
  if (near) {
    m.bullet.world->addMultiBody(m.bodies.arm.mb);
  } else {
    m.bullet.world->removeMultiBody(m.bodies.arm.mb);
  }
  m.bodies.arm_in_world = near;
}

}  // namespace wabench::harness::detail
