// Placement correction (eq. 17) and stacking (eq. 18) on the paper's Table 1.
#include <gtest/gtest.h>

#include "controller/placement.hpp"

namespace ctl = wabench::controller;
using ctl::Vec3;

TEST(Placement, ReproducesTable1) {
  // Target (-300, 300) mm; estimated offset r_hat = (-82.84, 1.66) mm (the table's correction
  // vector is -r_hat = (82.84, -1.66)); command (-217.16, 298.34) mm.
  const ctl::PlacementParams params;
  const auto cmd = ctl::corrected_placement(Vec3(-0.300, 0.300, 0.020),
                                            Vec3(-0.08284, 0.00166, -0.01), 0, params);
  EXPECT_NEAR(cmd.p_cmd_base.x(), -0.21716, 1e-12);
  EXPECT_NEAR(cmd.p_cmd_base.y(), 0.29834, 1e-12);
  EXPECT_NEAR(cmd.p_cmd_base.z(), 0.020, 1e-15);  // the task fixes z; r_z is not used
  EXPECT_FALSE(cmd.clamped);
  // Ideal correction of r = (-85, 0) mm gives the ideal corrected TCP (-215, 300) mm.
  const auto ideal =
      ctl::corrected_placement(Vec3(-0.3, 0.3, 0.02), Vec3(-0.085, 0.0, 0.0), 0, params);
  EXPECT_NEAR(ideal.p_cmd_base.x(), -0.215, 1e-12);
  EXPECT_NEAR(ideal.p_cmd_base.y(), 0.300, 1e-12);
  // Correction-command error |(-217.16, 298.34) - (-215, 300)| = 2.724 mm; the table's 2.73
  // comes from unrounded values.
  EXPECT_NEAR((cmd.p_cmd_base - ideal.p_cmd_base).head<2>().norm(), 0.00273, 1e-5);
}

TEST(Placement, StackingAddsLayerHeights) {
  ctl::PlacementParams params;
  params.layer_height_m = 0.041;
  for (int n = 0; n < 3; ++n) {
    const auto cmd =
        ctl::corrected_placement(Vec3(-0.3, 0.3, 0.02), Vec3(-0.057, 0.0, 0.0), n, params);
    EXPECT_NEAR(cmd.p_cmd_base.z(), 0.02 + n * 0.041, 1e-15);
    EXPECT_NEAR(cmd.p_cmd_base.x(), -0.243, 1e-12);
  }
}

TEST(Placement, NominalModeAndClamp) {
  ctl::PlacementParams params;
  params.correction = false;
  auto cmd = ctl::corrected_placement(Vec3(-0.3, 0.3, 0.02), Vec3(-0.085, 0.0, 0.0), 1, params);
  EXPECT_NEAR(cmd.p_cmd_base.x(), -0.3, 1e-15);
  EXPECT_NEAR(cmd.p_cmd_base.z(), 0.06, 1e-15);
  params.correction = true;
  params.max_correction_m = 0.05;
  cmd = ctl::corrected_placement(Vec3(-0.3, 0.3, 0.02), Vec3(-0.085, 0.0, 0.0), 0, params);
  EXPECT_TRUE(cmd.clamped);
  EXPECT_NEAR(cmd.p_cmd_base.x(), -0.25, 1e-12);
}
