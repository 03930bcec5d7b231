// Sleeping resting payloads (payload_sleep.hpp).
#include "payload_sleep.hpp"

namespace wabench::harness::detail {
namespace {

// Sleep of a resting payload: below kSleepSpeed, kSleepAngularSpeed for kSleepTime [s] with no
// movable collider's bounding box within kWakeDistance [m] of its own;
// it wakes when one comes that close.
constexpr double kSleepTime = 0.5;
// ... or for kSpawnSleepTime [s] when it has not moved since it was spawned at rest
constexpr double kSpawnSleepTime = 0.05;
constexpr double kWakeDistance = 0.01;

}  // namespace

void sleep_step(WorldState& m, const WorldParams& params, double dt_s) {
  if (!params.sleep_resting_payloads) return;
  for (Payload& p : m.payloads) {
    btRigidBody& body = *p.body;
    if (&body == m.stuck_body()) {
      p.still_s = 0.0;
      continue;
    }
    const bool near = collider_near(m, body, true, kWakeDistance);
    if (p.asleep) {
      if (!near) continue;
      // wake: dynamic again, at rest; its contacts kept their points and impulses
      make_dynamic(p);
      body.forceActivationState(DISABLE_DEACTIVATION);
      p.asleep = false;
      p.still_s = 0.0;
      continue;
    }
    const bool still = body.getLinearVelocity().length() < kSleepSpeed &&
                       body.getAngularVelocity().length() < kSleepAngularSpeed;
    p.still_s = still && !near ? p.still_s + dt_s : 0.0;
    if (p.still_s == 0.0) p.moved = true;
    if (p.still_s < (p.moved ? kSleepTime : kSpawnSleepTime)) continue;
    // sleep: only gravity and its supports act on it, so it would stay where it is; as a static
    // object the solver and the integrator skip it (its contacts with the supports are kept, so
    // resting_on_support still sees them)
    body.setLinearVelocity(btVector3(0.0, 0.0, 0.0));
    body.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
    make_static(body);
    body.forceActivationState(ISLAND_SLEEPING);
    p.asleep = true;
  }
}

}  // namespace wabench::harness::detail
