#pragma once
/// Randomized payloads and grasps from a seed: the block's mass, its CoM offset (along the
/// block's length up to about 100 mm; across the grip and vertically only within the block),
/// the grasp point along the block, and the pad friction. The same seed gives the same draw.

#include <cstdint>

#include "harness/world/world_params.hpp"

namespace wabench::harness {

/// Ranges of the draw (uniform in each).
struct PayloadRanges {
  double mass_min_kg = 0.5;
  double mass_max_kg = 1.5;
  double com_along_max_m = 0.100;      ///< |CoM x| along the block
  double com_across_fraction = 0.5;    ///< |CoM y| up to this share of the half width
  double com_vertical_fraction = 0.5;  ///< |CoM z| up to this share of the half height
  double grasp_point_max_m = 0.03;     ///< |grasp point| along the block from its centre
  double friction_min = 0.6;
  double friction_max = 1.0;
};

struct RandomPayload {
  PayloadSpec payload;
  double pad_friction = 0.8;
};

/// Draws a payload of the given size (the template's size and start are kept) from seed.
/// Throws std::invalid_argument for empty or inverted ranges, or offsets that leave the block.
RandomPayload random_payload(std::uint64_t seed, const PayloadSpec& size_template,
                             const PayloadRanges& ranges = {});

}  // namespace wabench::harness
