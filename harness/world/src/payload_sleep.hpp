#pragma once
// Contact mode: sleeping resting payloads.
//
// A payload that has been still (below kSleepSpeed 1 mm/s and kSleepAngularSpeed 5 mrad/s) for
// kSleepTime (0.5 s; kSpawnSleepTime 50 ms if it has not moved since it was spawned at rest),
// with no movable collider's bounding box (pad, arm link, awake or carried payload) within
// kWakeDistance (1 cm) of its own, sleeps: it becomes a static object, which the solver and the
// integrator skip; its contacts with its supports are kept, so resting_on_support still sees
// them. It wakes, dynamic again and at rest, when a movable collider comes that near.
//
// What it leaves out: anything acting on a sleeping payload but gravity and its supports, which
// at rest would have kept it where it is (a support that moves, a slow creep of a stack below
// the sleep speeds). Turned off by WorldParams::sleep_resting_payloads = false.

#include "world_state.hpp"

namespace wabench::harness::detail {

// Puts a payload to sleep that rests with nothing movable near it, wakes it when something
// comes near; the carried payload (rigid_grasp.hpp) never sleeps.
void sleep_step(WorldState& m, const WorldParams& params, double dt_s);

}  // namespace wabench::harness::detail
