// The runner's parts that test alone: safety supervisor, parameters, the robot program.
#include <gtest/gtest.h>

#include "robot/runner/register_map.hpp"
#include "robot/runner/robot_program.hpp"
#include "robot/runner/runner_params.hpp"
#include "robot/runner/safety.hpp"

namespace rn = wabench::runner;
namespace ctl = wabench::controller;

namespace {
ctl::ControllerInput input_at(double x, double y, double z) {
  ctl::ControllerInput in;
  in.tcp_pose_base << x, y, z, 3.14159, 0.0, 0.0;
  in.ft_raw_wrench << 0.0, 0.0, -11.0, 0.0, 0.0, 0.0;
  return in;
}
}  // namespace

TEST(RunnerSafety, StopsOnSafetyModeWorkspaceAndForce) {
  rn::SafetyLimits limits;
  limits.force_limit_samples = 1;
  rn::SafetySupervisor s{limits};
  EXPECT_EQ(s.check_input(input_at(0.0, 0.5, 0.2), 1), rn::StopReason::kNone);
  EXPECT_EQ(s.check_input(input_at(0.0, 0.5, 0.2), 3), rn::StopReason::kSafetyMode);
  EXPECT_EQ(s.check_input(input_at(0.0, 0.5, 0.9), 1), rn::StopReason::kWorkspace);
  auto pushed = input_at(0.0, 0.5, 0.2);
  pushed.ft_raw_wrench[0] = 60.0;
  EXPECT_EQ(s.check_input(pushed, 1), rn::StopReason::kForceLimit);
  auto nan = input_at(0.0, 0.5, 0.2);
  nan.tcp_pose_base[0] = std::nan("");
  EXPECT_EQ(s.check_input(nan, 1), rn::StopReason::kWorkspace);
  auto nan_force = input_at(0.0, 0.5, 0.2);
  nan_force.ft_raw_wrench[2] = std::nan("");
  EXPECT_EQ(s.check_input(nan_force, 1), rn::StopReason::kForceLimit);
}

TEST(RunnerSafety, ForceLimitNeedsConsecutiveSamples) {
  rn::SafetyLimits limits;  // force_limit_samples 3
  rn::SafetySupervisor s{limits};
  auto pushed = input_at(0.0, 0.5, 0.2);
  pushed.ft_raw_wrench[1] = 50.0;
  const auto calm = input_at(0.0, 0.5, 0.2);
  // A pad-impact transient: over, under, over, under: never three in a row.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.check_input(i % 2 == 0 ? pushed : calm, 1), rn::StopReason::kNone) << i;
  }
  EXPECT_EQ(s.check_input(pushed, 1), rn::StopReason::kNone);
  EXPECT_EQ(s.check_input(pushed, 1), rn::StopReason::kNone);
  EXPECT_EQ(s.check_input(pushed, 1), rn::StopReason::kForceLimit);
}

TEST(RunnerSafety, MissedPackagesPolicy) {
  rn::SafetyLimits limits;
  limits.max_missed_packages = 2;
  rn::SafetySupervisor s(limits);
  // Overdue packages count one by one; an arrival without a timestamp gap resets the count.
  EXPECT_EQ(s.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(s.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(s.package_arrived(1), rn::StopReason::kNone);
  EXPECT_EQ(s.missed_in_a_row(), 0);
  EXPECT_EQ(s.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(s.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(s.package_overdue(), rn::StopReason::kMissedDeadline);
  // Skipped packages show as a timestamp gap: two skipped are tolerated, three are not.
  rn::SafetySupervisor gaps(limits);
  EXPECT_EQ(gaps.package_arrived(3), rn::StopReason::kNone);
  EXPECT_EQ(gaps.missed_in_a_row(), 2);
  EXPECT_EQ(gaps.package_arrived(4), rn::StopReason::kMissedDeadline);
  // An overdue count is replaced by the exact gap once the package arrives: late, not lost.
  rn::SafetySupervisor late(limits);
  EXPECT_EQ(late.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(late.package_overdue(), rn::StopReason::kNone);
  EXPECT_EQ(late.package_arrived(1), rn::StopReason::kNone);
  EXPECT_EQ(late.missed_in_a_row(), 0);
  // max_missed_packages 0: the first missing package stops.
  limits.max_missed_packages = 0;
  rn::SafetySupervisor strict(limits);
  EXPECT_EQ(strict.package_arrived(2), rn::StopReason::kMissedDeadline);
}

TEST(RunnerSafety, ClampsCommands) {
  const rn::SafetySupervisor s{rn::SafetyLimits{}};
  ctl::ControllerOutput out;
  out.twist_base << 3.0, 0.0, 4.0, 0.0, 2.0, 0.0;
  out.accel_m_per_s2 = 50.0;
  s.clamp(out);
  EXPECT_NEAR(out.twist_base.head<3>().norm(), 0.5, 1e-12);
  EXPECT_NEAR(out.twist_base[0] / out.twist_base[2], 0.75, 1e-12);  // direction kept
  EXPECT_NEAR(out.twist_base.tail<3>().norm(), 0.5, 1e-12);
  EXPECT_EQ(out.accel_m_per_s2, 4.0);
  out.twist_base[1] = std::nan("");
  s.clamp(out);
  EXPECT_EQ(out.twist_base, ctl::Vec6::Zero());
}

TEST(RunnerParams, JsonRoundTripAndErrors) {
  rn::RunnerParams p;
  p.robot_host = "10.0.0.5";
  p.safety.max_missed_packages = 5;
  p.gripper.interface = rn::GripperInterface::kToolDigitalOutput;
  const auto j = rn::to_json(p);
  EXPECT_EQ(rn::to_json(rn::runner_params_from_json(j)), j);
  try {
    rn::runner_params_from_json(nlohmann::json::parse(R"({"safety": {"max_force": 1}})"));
    FAIL();
  } catch (const wabench::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("runner.safety.max_force"), std::string::npos);
  }
  try {
    rn::runner_params_from_json(
        nlohmann::json::parse(R"({"gripper": {"interface": "robotiq_urcap"}})"));
    FAIL();
  } catch (const wabench::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("urcap_preamble_file"), std::string::npos);
  }
  try {
    rn::runner_params_from_json(nlohmann::json::parse(R"({"safety": {"force_limit_samples": 0}})"));
    FAIL();
  } catch (const wabench::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("runner.safety.force_limit_samples"), std::string::npos);
  }
}

TEST(RobotProgram, RendersEveryPlaceholderAndKeepsTheProtocol) {
  rn::RunnerParams p;
  p.watchdog_hz = 250;
  p.stale_cycles = 3;
  const std::string program = rn::render_robot_program(p);
  EXPECT_EQ(program.find("{{"), std::string::npos);
  EXPECT_NE(program.find(rn::kProgramSignature), std::string::npos);
  EXPECT_NE(program.find("rtde_set_watchdog(\"input_int_register_24\", 250, \"stop\")"),
            std::string::npos);
  EXPECT_NE(program.find("speedl(xd, read_input_float_register(30), get_steptime())"),
            std::string::npos);
  EXPECT_NE(program.find("stopl("), std::string::npos);
  EXPECT_NE(program.find("write_output_integer_register(24, counter)"), std::string::npos);
  EXPECT_NE(program.find("set_tool_digital_out(0, gripper_close)"), std::string::npos);
  EXPECT_NE(program.find("stale_cycles < 3"), std::string::npos);
}

TEST(RegisterMap, RecipesUseRegistersFrom24Up) {
  for (const auto& name : rn::input_recipe_names()) {
    const auto n = std::stoi(name.substr(name.rfind('_') + 1));
    EXPECT_GE(n, 24) << name;
    EXPECT_LE(n, 47) << name;
  }
  EXPECT_EQ(rn::input_recipe_names().size(), 12u);
  EXPECT_EQ(rn::output_recipe_names().front(), "timestamp");
}
