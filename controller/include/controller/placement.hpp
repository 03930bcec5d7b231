#pragma once

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

struct PlacementCommand {
  Vec3 p_cmd_base = Vec3::Zero();  ///< corrected TCP position [m]
  bool clamped = false;            ///< the correction exceeded max_correction_m
};

/// Eqs. 17-18: p_cmd^(n) = p_nom - [r_x, r_y, 0] + [0, 0, n h]. With correction off the
/// horizontal term is dropped (nominal placement). The horizontal correction is clamped to
/// max_correction_m. Real-time safe.
PlacementCommand corrected_placement(const Vec3& p_nominal_base, const Vec3& r_hat_base, int layer,
                                     const PlacementParams& params);

}  // namespace wabench::controller
