// The trial config: the simulated robot takes what the controller decides on the real one too.
#include <gtest/gtest.h>

#include <string>

#include "config_leaves.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"

namespace hs = wabench::harness;
using nlohmann::json;

namespace {

std::string error_of(const json& j) {
  try {
    hs::trial_config_from_json(j);
  } catch (const wabench::config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrialConfig, TheGripForceAndStartAreTheControllers) {
  const auto c = hs::trial_config_from_json(json::parse(
      R"({"controller": {"gripper": {"grip_force_N": 60},
                         "task": {"waypoints": {"start_m": [-0.1, 0.4, 0.3]}}}})"));
  EXPECT_EQ(c.scene.grip_force_N, 60.0);
  EXPECT_EQ(c.scene.start_tcp_position_base_m, Eigen::Vector3d(-0.1, 0.4, 0.3));
  // The resolved config holds them once, in the controller, and reads back the same.
  json resolved = hs::to_json(c);
  EXPECT_FALSE(resolved.at("scene").contains("grip_force_N"));
  EXPECT_FALSE(resolved.at("scene").contains("start_tcp_position_base_m"));
  EXPECT_EQ(hs::to_json(hs::trial_config_from_json(resolved)), resolved);
  // A sweep axis sets the controller's field in the resolved base: the scene follows.
  resolved["controller"]["gripper"]["grip_force_N"] = 40.0;
  EXPECT_EQ(hs::trial_config_from_json(resolved).scene.grip_force_N, 40.0);
}

TEST(TrialConfig, ASceneValueThatContradictsTheControllerIsNamed) {
  const std::string grip = error_of(json::parse(
      R"({"scene": {"grip_force_N": 50}, "controller": {"gripper": {"grip_force_N": 100}}})"));
  EXPECT_NE(grip.find("scene.grip_force_N: got 50"), std::string::npos) << grip;
  EXPECT_NE(grip.find("controller.gripper.grip_force_N = 100"), std::string::npos) << grip;
  const std::string start =
      error_of(json::parse(R"({"scene": {"start_tcp_position_base_m": [0, 0.68, 0.1]}})"));
  EXPECT_NE(start.find("scene.start_tcp_position_base_m"), std::string::npos) << start;
  EXPECT_NE(start.find("controller.task.waypoints.start_m"), std::string::npos) << start;
  // Repeating the controller's value is fine.
  EXPECT_EQ(error_of(json::parse(R"({"scene": {"grip_force_N": 100}})")), "");
}

TEST(TrialConfig, TheControlPeriodIsTheControllers) {
  const auto c = hs::trial_config_from_json(
      json::parse(R"({"controller": {"safety": {"nominal_period_s": 0.004}}})"));
  EXPECT_EQ(c.scene.control_period_s, 0.004);
  EXPECT_FALSE(hs::to_json(c).at("scene").contains("control_period_s"));
  // The world has no period of its own to set.
  const std::string period = error_of(json::parse(R"({"scene": {"control_period_s": 0.004}})"));
  EXPECT_NE(period.find("unknown key scene.control_period_s"), std::string::npos) << period;
  // A period the physics step does not divide names both.
  const std::string steps = error_of(json::parse(
      R"({"scene": {"physics_dt_s": 0.002}, "controller": {"safety": {"nominal_period_s": 0.003}}})"));
  EXPECT_NE(steps.find("physics_dt_s"), std::string::npos) << steps;
  EXPECT_NE(steps.find("controller.safety.nominal_period_s"), std::string::npos) << steps;
}

// One field list reads and validates: whatever number of the config is set to an extreme, the
// error (if any) names that very field, so no field is read without its rule or checked under
// another name. Runs over every section wabench reads (scene, controller, sensor, trial).
TEST(TrialConfig, EveryFieldIsCheckedUnderItsOwnPath) {
  const json base = hs::resolve_trial_config(json::parse(R"({"trial": {"objects": [{}]}})"));
  int refused = 0;
  std::size_t leaves = 0;
  for (const auto& wrong :
       wabench::test::errors_naming_another_field(base, "", error_of, refused, leaves))
    ADD_FAILURE() << wrong;
  ASSERT_GT(leaves, 150u);
  // Most numbers have a range (122 of the 2 x 154 extremes are refused); waypoints, offsets and
  // the like take any finite value.
  EXPECT_GT(refused, static_cast<int>(leaves / 2));
  // The same rule holds for a struct built in code: one message for both.
  hs::TrialConfig c = hs::trial_config_from_json(base);
  c.controller.admittance.mass_kg[1] = -1.0;
  try {
    c.controller.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    json j = base;
    j["controller"]["admittance"]["mass_kg"][1] = -1.0;
    EXPECT_EQ(error_of(j), e.what());
    EXPECT_EQ(std::string(e.what()),
              "invalid value at controller.admittance.mass_kg[1]: got -1, expected a finite number "
              "> 0");
  }
}
