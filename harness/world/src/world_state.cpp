// The queries the units share (world_state.hpp).
#include "world_state.hpp"

#include <algorithm>

namespace wabench::harness::detail {

bool collider_near(const WorldState& s, const btRigidBody& body, bool movable_only, double gap_m) {
  auto box_of = [](const btCollisionObject& object, btVector3& lo, btVector3& hi) {
    object.getCollisionShape()->getAabb(object.getWorldTransform(), lo, hi);
  };
  const btBroadphaseProxy* self = body.getBroadphaseHandle();
  btVector3 lo, hi;
  box_of(body, lo, hi);
  const btVector3 grow(gap_m, gap_m, gap_m);
  lo -= grow;
  hi += grow;
  const btCollisionObject* stuck = s.stuck_body();
  const btCollisionObjectArray& objects = s.bullet.world->getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    const btCollisionObject* other = objects[i];
    if (other == &body) continue;
    if (movable_only && other->isStaticObject() && other != stuck) continue;
    if (!movable_only && std::find(s.links.gripper_objects.begin(), s.links.gripper_objects.end(),
                                   other) != s.links.gripper_objects.end()) {
      continue;
    }
    const btBroadphaseProxy* proxy = other->getBroadphaseHandle();
    if ((proxy->m_collisionFilterGroup & self->m_collisionFilterMask) == 0 ||
        (self->m_collisionFilterGroup & proxy->m_collisionFilterMask) == 0) {
      continue;
    }
    btVector3 other_lo, other_hi;
    box_of(*other, other_lo, other_hi);
    if (TestAabbAgainstAabb2(lo, hi, other_lo, other_hi)) return true;
  }
  return false;
}

}  // namespace wabench::harness::detail
