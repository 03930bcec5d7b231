#include "harness/world/payload_generator.hpp"

#include <random>
#include <stdexcept>
#include <string>

namespace wabench::harness {

RandomPayload random_payload(std::uint64_t seed, const PayloadSpec& size_template,
                             const PayloadRanges& r) {
  const auto check = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("invalid payload range: " + what);
  };
  check(r.mass_min_kg > 0.0 && r.mass_min_kg <= r.mass_max_kg, "mass_min_kg <= mass_max_kg, > 0");
  check(r.com_along_max_m >= 0.0 && r.com_along_max_m < 0.45 * size_template.size_m.x(),
        "com_along_max_m within the block's half length (x 0.9)");
  check(r.com_across_fraction >= 0.0 && r.com_across_fraction < 0.9,
        "com_across_fraction in [0, 0.9)");
  check(r.com_vertical_fraction >= 0.0 && r.com_vertical_fraction < 0.9,
        "com_vertical_fraction in [0, 0.9)");
  check(r.grasp_point_max_m >= 0.0 && r.grasp_point_max_m < 0.5 * size_template.size_m.x(),
        "grasp_point_max_m within the block");
  check(r.friction_min > 0.0 && r.friction_min <= r.friction_max, "friction_min <= friction_max");
  // SplitMix64-seeded engine; uniform draws built from raw bits so the values do not depend on
  // the standard library's distribution implementations.
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  const auto uniform = [&](double lo, double hi) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  };
  RandomPayload out;
  out.payload = size_template;
  out.payload.mass_kg = uniform(r.mass_min_kg, r.mass_max_kg);
  const Eigen::Vector3d half = 0.5 * size_template.size_m;
  out.payload.com_offset_block_m =
      Eigen::Vector3d(uniform(-r.com_along_max_m, r.com_along_max_m),
                      uniform(-r.com_across_fraction, r.com_across_fraction) * half.y(),
                      uniform(-r.com_vertical_fraction, r.com_vertical_fraction) * half.z());
  out.payload.grasp_point_m = uniform(-r.grasp_point_max_m, r.grasp_point_max_m);
  out.pad_friction = uniform(r.friction_min, r.friction_max);
  return out;
}

}  // namespace wabench::harness
