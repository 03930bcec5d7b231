#pragma once
// The step pipeline's creep law: micro-slip of a held payload below gross slip, modelled on
// purpose (Bullet's own creep is unconverged friction and vanishes with more solver iterations).
// From the grasp's load ratio lambda (grasp.hpp), above the onset lambda_0
// (WorldParams::creep_onset_load_ratio) the rate
//   rate = min(creep_max_rate, k_creep (lambda - lambda_0) / max(1e-3, 1 - lambda))
// moves the payload relative to the pads, quasi-statically, normal to the limit surface and
// against the friction the pads exert; the pad-payload contact anchors on the payload move back
// by the creep (the contact slid, the anchor stays with the pad), so the wrench follows the
// creeping pose. Its rate is the law's, within 2 %, at 40 and at 200 solver iterations.
// WorldParams::creep_rate_gain_rad_per_s = 0 turns it off.

#include <array>

#include "grasp.hpp"
#include "world_state.hpp"

namespace wabench::harness::detail {

// One physics step of the creep law on the held payload (WorldState::contact.held_payload) under
// the pads' loads `held` at load ratio `lambda`; adds the angle turned to creep_angle_rad.
void creep_step(WorldState& m, const WorldParams& params, const GraspFrame& frame,
                const std::array<PadLoad, 2>& held, double lambda, double dt_s);

}  // namespace wabench::harness::detail
