#include "controller/placement.hpp"

namespace wabench::controller {

PlacementCommand corrected_placement(const Vec3& p_nominal_base, const Vec3& r_hat_base, int layer,
                                     const PlacementParams& params) {
  PlacementCommand out;
  Vec3 correction(-r_hat_base.x(), -r_hat_base.y(), 0.0);
  if (!params.correction) correction.setZero();
  if (correction.norm() > params.max_correction_m) {
    correction = clamp_norm(correction, params.max_correction_m);
    out.clamped = true;
  }
  out.p_cmd_base = p_nominal_base + correction + Vec3(0.0, 0.0, layer * params.layer_height_m);
  return out;
}

}  // namespace wabench::controller
