// The runner's parts that test alone: safety supervisor, parameters, the robot program.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

#include "config_leaves.hpp"
#include "robot/rtde/fields.hpp"
#include "robot/runner/gripper_requests.hpp"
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

// One field list reads and validates the runner section: a number set to an extreme is refused
// naming that very field, or accepted.
TEST(RunnerParams, EveryFieldIsCheckedUnderItsOwnPath) {
  rn::RunnerParams p;
  p.frequency_hz = 500.0;  // so that the optional field is listed too
  const auto read = [](const nlohmann::json& j) {
    try {
      rn::runner_params_from_json(j);
    } catch (const wabench::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  int refused = 0;
  std::size_t leaves = 0;
  for (const auto& wrong :
       wabench::test::errors_naming_another_field(rn::to_json(p), "runner", read, refused, leaves))
    ADD_FAILURE() << wrong;
  EXPECT_EQ(leaves, 25u);
  EXPECT_GT(refused, static_cast<int>(leaves));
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

namespace {
std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const std::string kVirtualPreamble =
    std::string(WABENCH_URSCRIPT_DIR) + "/virtual_robotiq_preamble.script";

// Comma-separated items of an argument or parameter list (none nest in these scripts).
int items(const std::string& list) {
  if (list.find_first_not_of(" \t") == std::string::npos) return 0;
  int n = 1;
  for (const char c : list) n += c == ',' ? 1 : 0;
  return n;
}
}  // namespace

// The layout UR's primary/secondary interface takes, line by line, for every gripper interface:
// the first line `def wabench_speedl():` in column 1, the last `end`, every line between blank or
// indented (comments and the URCap preamble inside the def), nothing after the end.
TEST(RobotProgram, EveryInterfaceRendersOneDefInUrsLayout) {
  for (const auto interface :
       {rn::GripperInterface::kRobotiqUrcap, rn::GripperInterface::kRobotiqSocket,
        rn::GripperInterface::kToolDigitalOutput}) {
    rn::RunnerParams p;
    p.gripper.interface = interface;
    p.gripper.urcap_preamble_file = kVirtualPreamble;
    const std::string program = rn::render_robot_program(p);
    ASSERT_FALSE(program.empty());
    EXPECT_EQ(program.back(), '\n');
    std::vector<std::string> lines;
    std::istringstream in(program);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    ASSERT_GE(lines.size(), 3U);
    EXPECT_EQ(lines.front(), rn::kProgramSignature);
    EXPECT_EQ(lines.back(), "end");
    for (std::size_t i = 1; i + 1 < lines.size(); ++i)
      EXPECT_TRUE(lines[i].find_first_not_of(' ') != 0)
          << "line " << i + 1 << " outside the def: '" << lines[i] << "'";
    if (interface == rn::GripperInterface::kRobotiqUrcap) {
      // The preamble's own definitions sit inside the program's.
      EXPECT_NE(program.find("\n  def rq_activate_and_wait("), std::string::npos);
    }
  }
}

// A static check that would fail on the robot only: every rq_ function the rendered program
// calls outside its definitions is defined by the shipped stand-in for the URCap preamble,
// with a parameter list that takes the call's arguments.
TEST(RobotProgram, UrcapCallsAreDefinedByThePreamble) {
  rn::RunnerParams p;
  p.gripper.interface = rn::GripperInterface::kRobotiqUrcap;
  p.gripper.urcap_preamble_file = kVirtualPreamble;
  const std::string program = rn::render_robot_program(p);

  std::map<std::string, std::pair<int, int>> defined;  // name -> [required, all]
  const std::string preamble = file_text(kVirtualPreamble);
  static const std::regex kDef(R"re(def\s+(rq_\w+)\s*\(([^)]*)\)\s*:)re");
  for (std::sregex_iterator it(preamble.begin(), preamble.end(), kDef), end; it != end; ++it) {
    const std::string params = (*it)[2].str();
    const int all = items(params);
    int optional = 0;
    for (const char c : params) optional += c == '=' ? 1 : 0;
    defined[(*it)[1].str()] = {all - optional, all};
  }
  ASSERT_GE(defined.size(), 8U);

  int checked = 0;
  static const std::regex kCall(R"re(\b(rq_\w+)\s*\(([^()]*)\))re");
  std::istringstream lines(program);
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    if (line.find("def ") != std::string::npos) continue;
    for (std::sregex_iterator it(line.begin(), line.end(), kCall), end; it != end; ++it) {
      const std::string name = (*it)[1].str();
      const auto def = defined.find(name);
      ASSERT_NE(def, defined.end()) << name << " is called but not defined: " << line;
      const int args = items((*it)[2].str());
      EXPECT_GE(args, def->second.first) << line;
      EXPECT_LE(args, def->second.second) << line;
      ++checked;
    }
  }
  // activate, force, speed, close, open, motion complete, object detected, position
  EXPECT_EQ(checked, 8);
  EXPECT_EQ(program.find("rq_is_gripper_moving"), std::string::npos);
  // URScript's and/or take booleans only: no Python-style "x and 1 or 0".
  EXPECT_EQ(program.find(" and 1 or 0"), std::string::npos);
  // Activation before the watchdog is armed, i.e. before the arm can move.
  EXPECT_LT(program.find("rq_activate_and_wait()"), program.find("rtde_set_watchdog("));
}

// The URCap's 0-100 % is the 2F-140's range above its least force and speed (FOR 0 is 10 N), and
// the main loop calls the gripper again when the force or speed register changes while closed.
TEST(RobotProgram, UrcapPercentIsAffineAndANewForceWhileClosedCallsAgain) {
  rn::RunnerParams p;
  p.gripper.interface = rn::GripperInterface::kRobotiqUrcap;
  p.gripper.urcap_preamble_file = kVirtualPreamble;
  const std::string program = rn::render_robot_program(p);
  EXPECT_NE(program.find("wabench_force_norm = (gripper_force - 10) / 1.15"), std::string::npos);
  EXPECT_NE(program.find("wabench_speed_norm = (gripper_speed - 0.03) / 0.0022"),
            std::string::npos);
  EXPECT_NE(program.find("rq_set_force_norm(wabench_force_norm)"), std::string::npos);
  EXPECT_NE(program.find("if wabench_force_norm < 0:"), std::string::npos);
  EXPECT_NE(program.find("elif wabench_force_norm > 100:"), std::string::npos);
  EXPECT_NE(program.find("if close_cmd != gripper_close or (close_cmd and (force_cmd != "
                         "gripper_force or speed_cmd != gripper_speed)):"),
            std::string::npos);
}

TEST(RobotProgram, RefusesAPreambleThatLacksACalledFunction) {
  const std::string path = ::testing::TempDir() + "wabench_old_preamble.script";
  rn::RunnerParams p;
  p.gripper.interface = rn::GripperInterface::kRobotiqUrcap;
  p.gripper.urcap_preamble_file = path;
  {
    std::ofstream out(path);
    out << std::regex_replace(file_text(kVirtualPreamble), std::regex("rq_is_motion_complete"),
                              "rq_is_gripper_moving");
  }
  try {
    rn::render_robot_program(p);
    FAIL() << "a preamble without rq_is_motion_complete was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rq_is_motion_complete"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
  {
    std::ofstream out(path);
    out << std::regex_replace(file_text(kVirtualPreamble),
                              std::regex(R"(def rq_close\(gripper_socket="1"\))"),
                              "def rq_close(position, gripper_socket=\"1\")");
  }
  try {
    rn::render_robot_program(p);
    FAIL() << "rq_close() called with too few arguments was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rq_close takes 1-2 arguments"), std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

TEST(RobotProgram, RobotiqSocketRendersNoGripperCall) {
  rn::RunnerParams p;
  p.gripper.interface = rn::GripperInterface::kRobotiqSocket;
  const std::string program = rn::render_robot_program(p);
  EXPECT_EQ(program.find("{{"), std::string::npos);
  EXPECT_EQ(program.find("rq_"), std::string::npos);
  EXPECT_EQ(program.find("set_tool_digital_out"), std::string::npos);
  EXPECT_NE(program.find("write_output_integer_register(26, 0)"), std::string::npos);
  EXPECT_NE(program.find("write_output_float_register(24, -1.0)"), std::string::npos);
}

TEST(RunnerParams, RobotiqSocketFields) {
  rn::RunnerParams p;
  EXPECT_EQ(p.gripper.socket_port, 63352);
  EXPECT_EQ(p.gripper.socket_host, "");
  const auto parsed = rn::runner_params_from_json(nlohmann::json::parse(
      R"({"gripper": {"interface": "robotiq_socket", "socket_host": "10.0.0.7",
                      "socket_port": 1234}})"));
  EXPECT_EQ(parsed.gripper.interface, rn::GripperInterface::kRobotiqSocket);
  EXPECT_EQ(parsed.gripper.socket_host, "10.0.0.7");
  EXPECT_EQ(parsed.gripper.socket_port, 1234);
  EXPECT_EQ(rn::to_json(rn::runner_params_from_json(rn::to_json(parsed))), rn::to_json(parsed));
  try {
    rn::runner_params_from_json(nlohmann::json::parse(R"({"gripper": {"socket_port": 0}})"));
    FAIL();
  } catch (const wabench::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("runner.gripper.socket_port"), std::string::npos);
  }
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

// Every field the runner binds has, in C++, the type the RTDE field table gives it: a recipe
// the controller answers with the table's types binds, so a mistyped member fails here.
struct TableTypeCheck {
  bool input;
  template <typename T>
  void operator()(const std::string& name, wabench::rtde::BoundField<T>&) {
    const auto spec =
        input ? wabench::rtde::find_input_spec(name) : wabench::rtde::find_output_spec(name);
    ASSERT_TRUE(spec.has_value()) << name << " is not in the RTDE field table";
    EXPECT_EQ(spec->type, wabench::rtde::BoundField<T>::kType) << name;
  }
};

TEST(RegisterMap, EveryBoundFieldHasTheTablesType) {
  rn::OutputFields outputs;
  TableTypeCheck out_check{false};
  rn::visit_fields(out_check, outputs);
  rn::InputFields inputs;
  TableTypeCheck in_check{true};
  rn::visit_fields(in_check, inputs);
  EXPECT_EQ(rn::output_recipe_names().size(), 15u);
  EXPECT_EQ(rn::input_recipe_names().size(), 12u);
}

TEST(RegisterMap, ARecipeOfTheTablesTypesBindsAndAMistypedOneIsASetupError) {
  std::vector<wabench::rtde::RecipeField> fields;
  for (const std::string& name : rn::output_recipe_names())
    fields.push_back({name, wabench::rtde::find_output_spec(name)->type});
  const rn::OutputFields bound = rn::bind_outputs(wabench::rtde::Recipe(1, fields));
  const auto names = rn::output_recipe_names();
  const auto position = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  EXPECT_EQ(bound.runtime_state.index(), position("runtime_state"));
  fields[position("runtime_state")].type = wabench::rtde::FieldType::kInt32;  // as INT32
  EXPECT_THROW(rn::bind_outputs(wabench::rtde::Recipe(1, fields)), wabench::rtde::BindError);
}

TEST(RunnerParams, OneControlPeriod) {
  rn::RunnerParams runner;
  ctl::ControllerParams c;
  EXPECT_EQ(rn::check_control_period(runner, c), 500.0);
  runner.frequency_hz = 500.0;  // repeating it is fine
  EXPECT_EQ(rn::check_control_period(runner, c), 500.0);
  runner.frequency_hz = 250.0;
  try {
    rn::check_control_period(runner, c);
    ADD_FAILURE() << "accepted runner.frequency_hz 250 with a 2 ms controller";
  } catch (const wabench::config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("runner.frequency_hz = 250"), std::string::npos) << what;
    EXPECT_NE(what.find("controller.safety.nominal_period_s = 0.002"), std::string::npos) << what;
  }
  runner.frequency_hz.reset();
  c.safety.nominal_period_s = 0.003;
  c.safety.max_period_s = 0.03;
  EXPECT_THROW(rn::check_control_period(runner, c), wabench::config::ConfigError);
  c.safety.nominal_period_s = 0.004;
  runner.watchdog_hz = 125;
  EXPECT_EQ(rn::check_control_period(runner, c), 250.0);
  runner.watchdog_hz = 250;  // a command every 4 ms against a 4 ms watchdog: too tight
  EXPECT_THROW(rn::check_control_period(runner, c), wabench::config::ConfigError);
}

// A new force while closed is the close again where the interface can set a force, and skipped
// (counted once per new value) on a tool digital output; while open it waits for the next move.
TEST(GripperRequests, ResendsTheCloseWithANewForceOnlyWhereTheGripperCanTakeIt) {
  using rn::GripperChange;
  EXPECT_TRUE(rn::can_set_grip_force(rn::GripperInterface::kRobotiqUrcap));
  EXPECT_TRUE(rn::can_set_grip_force(rn::GripperInterface::kRobotiqSocket));
  EXPECT_FALSE(rn::can_set_grip_force(rn::GripperInterface::kToolDigitalOutput));
  const ctl::GripperCommand open60{false, 60.0, 0.1};
  const ctl::GripperCommand close60{true, 60.0, 0.1};
  const ctl::GripperCommand close100{true, 100.0, 0.1};
  const ctl::GripperCommand close100_fast{true, 100.0, 0.2};

  rn::GripperRequests urcap(true);
  EXPECT_EQ(urcap.update(open60), GripperChange::kNone);  // open already
  EXPECT_EQ(urcap.sent().force_N, 0.0);
  EXPECT_EQ(urcap.update(close60), GripperChange::kMove);
  EXPECT_EQ(urcap.update(close60), GripperChange::kNone);
  EXPECT_EQ(urcap.update(close100), GripperChange::kRegrip);
  EXPECT_TRUE(urcap.sent().close);
  EXPECT_EQ(urcap.sent().force_N, 100.0);
  EXPECT_EQ(urcap.update(close100), GripperChange::kNone);
  EXPECT_EQ(urcap.update(close100_fast), GripperChange::kRegrip);
  EXPECT_EQ(urcap.sent().speed_m_per_s, 0.2);
  EXPECT_EQ(urcap.update(open60), GripperChange::kMove);
  EXPECT_EQ(urcap.update({false, 80.0, 0.1}), GripperChange::kNone);  // open: kept for later
  EXPECT_EQ(urcap.sent().force_N, 60.0);
  EXPECT_EQ(urcap.update({true, 80.0, 0.1}), GripperChange::kMove);
  EXPECT_EQ(urcap.sent().force_N, 80.0);
  EXPECT_EQ(urcap.skipped_regrips(), 0);

  rn::GripperRequests tool(false);
  EXPECT_EQ(tool.update(close60), GripperChange::kMove);
  EXPECT_EQ(tool.update(close100), GripperChange::kRegripSkipped);
  EXPECT_EQ(tool.update(close100), GripperChange::kNone);
  EXPECT_EQ(tool.sent().force_N, 60.0);  // the registers keep the force of the close
  EXPECT_EQ(tool.skipped_regrips(), 1);
  EXPECT_EQ(tool.update(close100_fast), GripperChange::kRegripSkipped);
  EXPECT_EQ(tool.skipped_regrips(), 2);
  EXPECT_EQ(tool.update(open60), GripperChange::kMove);
  EXPECT_FALSE(tool.sent().close);
}
