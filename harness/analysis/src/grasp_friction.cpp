#include "harness/analysis/grasp_friction.hpp"

#include <cmath>

namespace wabench::harness {

double rectangle_mean_radius_m(double a_m, double b_m) {
  // Integral of sqrt(x^2 + y^2) over the quarter [0, p] x [0, q], times 4, over the area.
  const double p = 0.5 * a_m;
  const double q = 0.5 * b_m;
  const double d = std::hypot(p, q);
  const double quarter =
      (2.0 * p * q * d + p * p * p * std::log((q + d) / p) + q * q * q * std::log((p + d) / q)) /
      6.0;
  return quarter / (p * q);
}

double slip_threshold_mu(const TwoPadGrasp& grasp, const PayloadLoad& load) {
  const double w = load.mass_kg * load.specific_force_m_per_s2;
  const double f = 0.5 * w;
  const double tau = 0.5 * w * load.lever_m;
  const double rho = rectangle_mean_radius_m(grasp.pad_length_m, grasp.pad_width_m);
  return std::hypot(f, tau / rho) / grasp.normal_force_N;
}

double corner_contact_torsion_ratio(double a_m, double b_m) {
  return 0.5 * std::hypot(a_m, b_m) / rectangle_mean_radius_m(a_m, b_m);
}

}  // namespace wabench::harness
