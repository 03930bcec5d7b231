// The analytic two-pad grasp model used to validate the simulated grasp.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/analysis/grasp_friction.hpp"

namespace hs = wabench::harness;

TEST(GraspFriction, MeanRadiusMatchesNumericalIntegration) {
  for (const auto& [a, b] :
       {std::pair{0.038, 0.022}, std::pair{0.02, 0.02}, std::pair{0.1, 0.01}}) {
    const int n = 1000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        sum += std::hypot((i + 0.5) / n * a - a / 2, (j + 0.5) / n * b - b / 2);
    EXPECT_NEAR(hs::rectangle_mean_radius_m(a, b), sum / (n * n), 1e-7) << a << " x " << b;
  }
}

TEST(GraspFriction, SquarePadCornerContactsOverstateTorsionBy185Percent) {
  // Corner radius over a uniform square pad's mean radius: sqrt(2) / ((sqrt(2) + asinh(1)) / 3)
  // = 1.848.
  EXPECT_NEAR(hs::corner_contact_torsion_ratio(0.02, 0.02), 1.848, 0.001);
}

TEST(GraspFriction, ThresholdLimits) {
  hs::TwoPadGrasp g;
  hs::PayloadLoad centred;
  centred.lever_m = 0.0;  // pure weight: 2 mu N >= m g
  EXPECT_NEAR(hs::slip_threshold_mu(g, centred), 9.81 / 200.0, 1e-12);
  hs::PayloadLoad offset;
  offset.lever_m = 0.08;
  const double rho = hs::rectangle_mean_radius_m(g.pad_length_m, g.pad_width_m);
  EXPECT_NEAR(hs::slip_threshold_mu(g, offset), 0.5 * 9.81 * std::hypot(1.0, 0.08 / rho) / 100.0,
              1e-12);
  // Doubling the grip halves the threshold; accelerating upward raises it.
  hs::TwoPadGrasp strong = g;
  strong.normal_force_N = 200.0;
  EXPECT_NEAR(hs::slip_threshold_mu(strong, offset), 0.5 * hs::slip_threshold_mu(g, offset), 1e-12);
  hs::PayloadLoad lifting = offset;
  lifting.specific_force_m_per_s2 = 12.0;
  EXPECT_GT(hs::slip_threshold_mu(g, lifting), hs::slip_threshold_mu(g, offset));
}
