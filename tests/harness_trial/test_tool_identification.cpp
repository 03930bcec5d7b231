// The tool identification on the Bullet UR5e against the URDF's gripper: the gripper body and
// its open pads (1.1 kg, CoM 72.7 mm out along the flange's z) found by the CoM window's motion,
// the sensor model's noise, drift and bias in the way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "controller/tool_identification.hpp"
#include "harness/trial/trial.hpp"
#include "robot/config/json_fields.hpp"

namespace hs = wabench::harness;
namespace ctl = wabench::controller;

// The URDF's numbers (robot/model/urdf/ur5e_2f140.urdf): body 1.0 kg at 60 mm, pads 0.05 kg each
// at the TCP (200 mm), symmetric across the closing axis.
constexpr double kMass_kg = 1.1;
constexpr double kComZ_m = (1.0 * 0.060 + 0.1 * 0.200) / 1.1;

// Measured over seeds 1-30: mass error mean -0.36 g, std 1.9 g; CoM error std 0.078 / 0.069 /
// 0.142 mm; rms z-scores 0.84 / 1.07 / 1.07 / 0.96: each error within 4 of its stds and 8 g /
// 0.3 mm (x, y) / 0.5 mm (z), the z-scores' rms 0.6-1.5.
TEST(ToolIdentificationSim, FindsTheUrdfGripperWithAStdThatCoversTheError) {
  const nlohmann::json config =
      wabench::config::read_json_file(WABENCH_SWEEPS_DIR "/paper_representative.json");
  double z2[4] = {0, 0, 0, 0};
  const int seeds = 30;
  for (int seed = 1; seed <= seeds; ++seed) {
    hs::TrialConfig tc = hs::trial_config_from_json(config);
    tc.trial.seed = static_cast<std::uint64_t>(seed);
    ctl::ToolIdentifier identifier(tc.controller, {});
    hs::run_trial(tc, identifier);
    ASSERT_EQ(identifier.stage(), ctl::ToolIdStage::kDone) << "seed " << seed;
    const ctl::ToolEstimate& e = identifier.estimate();
    ASSERT_TRUE(e.valid) << "seed " << seed;
    const double err[4] = {e.mass_kg - kMass_kg, e.com_sensor_m.x(), e.com_sensor_m.y(),
                           e.com_sensor_m.z() - kComZ_m};
    const double sd[4] = {e.mass_std_kg, e.com_std_sensor_m.x(), e.com_std_sensor_m.y(),
                          e.com_std_sensor_m.z()};
    const double bound[4] = {0.008, 0.3e-3, 0.3e-3, 0.5e-3};
    std::printf("seed %2d: mass %.4f kg (std %.4f), CoM %.3f %.3f %.3f mm (std %.3f %.3f %.3f)\n",
                seed, e.mass_kg, sd[0], e.com_sensor_m.x() * 1e3, e.com_sensor_m.y() * 1e3,
                e.com_sensor_m.z() * 1e3, sd[1] * 1e3, sd[2] * 1e3, sd[3] * 1e3);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT(std::abs(err[i]), bound[i]) << "seed " << seed << " component " << i;
      EXPECT_LT(std::abs(err[i]), 4.0 * sd[i]) << "seed " << seed << " component " << i;
      z2[i] += err[i] * err[i] / (sd[i] * sd[i]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    const double rms = std::sqrt(z2[i] / seeds);
    std::printf("component %d: rms z-score %.2f\n", i, rms);
    EXPECT_GT(rms, 0.6) << i;
    EXPECT_LT(rms, 1.5) << i;
  }
}
