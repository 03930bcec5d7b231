#pragma once
// Contact mode: rigid carriage of a sticking grasp.
//
// Once the held payload's load ratio (grasp.hpp) has stayed below kStickEnterShare (0.9) x the
// creep onset for kStickSettleTime (50 ms), with the gripper closing, the pads still (below
// 1 mm/s), the payload moving with the gripper base (below 1 mm/s and 5 mrad/s relative to it)
// and no other collider near, the payload becomes a static, non-responding object moved with the
// gripper base; its pad contacts are tracked, not solved (the dispatcher skips their
// narrowphase, GraspDispatcher), and keep their points and impulses. Each step the pads' load
// on it follows from its motion (Newton-Euler) and enters the wrench and the pad normal forces
// (each pad the grip force plus half the load along the closing axis). The contacts resume,
// warm-started from their last impulses, when the load ratio passes the creep onset, another
// collider's bounding box comes within kStickGap (1 mm) plus its corners' way in
// kStickLookahead (20 ms), or the gripper is commanded.
//
// What it leaves out: the solver's friction rows of the pad contacts while carried (the grasp
// cannot slip or creep then, which below the creep onset it would not anyway), contact of the
// carried payload with anything (it is released before), and pad compliance under the load (the
// pads hold where they stopped). Kinematic arm only (the gripper's own multibody). Turned off by
// WorldParams::grasp_stick_switching = false.

#include <Eigen/Core>

#include "grasp.hpp"
#include "world_state.hpp"

namespace wabench::harness::detail {

// While carried: the held payload is the carried one; releases it when the load ratio passes the
// creep onset or something comes near.
void hold_rigid_grasp(WorldState& m, const WorldParams& params, const GraspFrame& frame);
// While not carried: counts how long the held payload's grasp has been settled at load ratio
// `lambda`, and switches it to rigid carriage after kStickSettleTime. True when it switched.
bool settle_rigid_grasp(WorldState& m, const WorldParams& params, double lambda, double dt_s);
// Back to a dynamic payload in its pad contacts, moving as it moved with the gripper; no-op when
// nothing is carried.
void release_rigid_grasp(WorldState& m);
// The carried payload where the gripper base carries it, moving with it.
void place_stuck_payload(WorldState& m);
// The carried payload's share of the wrench (it pushes back on the gripper with the pads' force
// on it, its rate of momentum change minus its weight, lever arms about `origin`), added to
// f_on_gripper and tau_on_gripper, and the pads' normal forces it implies.
void carried_payload_load(WorldState& m, const WorldParams& params, const Eigen::Vector3d& g,
                          const Eigen::Vector3d& origin, double dt_s, Eigen::Vector3d& f_on_gripper,
                          Eigen::Vector3d& tau_on_gripper);

}  // namespace wabench::harness::detail
