// Recognising the runner's program, cutting a script stream into programs, and the register
// program's cycle semantics against a recording backend (no sockets, no clock).

#include <gtest/gtest.h>

#include "harness/virtual_robot/script_program.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/runner/robot_program.hpp"
#include "script_text.hpp"

namespace wabench::harness {
namespace {

using test::replace_all;
using test::wabench_script;

// Remembers the last command of each kind; reports a settable TCP speed.
class RecordingBackend final : public RobotBackend {
 public:
  void step_cycle() override { ++cycles; }
  double timestamp_s() const override { return static_cast<double>(cycles) * kCyclePeriod_s; }
  RobotSnapshot snapshot() override { return {}; }
  void command_speedl(const Vec6& twist_base, double accel_m_per_s2) override {
    ++speedl_calls;
    twist = twist_base;
    accel = accel_m_per_s2;
    stopped = false;
  }
  void command_stop(double decel_m_per_s2) override {
    ++stop_calls;
    decel = decel_m_per_s2;
    stopped = true;
  }
  void command_gripper(bool close, double force_N, double speed_m_per_s) override {
    ++gripper_calls;
    gripper_close = close;
    grip_force_N = force_N;
    finger_speed = speed_m_per_s;
  }

  long long cycles = 0;
  int speedl_calls = 0;
  int stop_calls = 0;
  int gripper_calls = 0;
  Vec6 twist = Vec6::Zero();
  double accel = 0.0;
  double decel = 0.0;
  bool stopped = false;
  bool gripper_close = false;
  double grip_force_N = 0.0;
  double finger_speed = 0.0;
};

TEST(ParseWabenchProgram, RecognisesTheRunnersScriptAndReadsItsValues) {
  const ProgramParse parse = parse_wabench_program(wabench_script("12.5", "7", "1.5"));
  ASSERT_TRUE(parse.program.has_value()) << parse.error;
  const WabenchProgram& p = *parse.program;
  EXPECT_EQ(p.watchdog_input, "input_int_register_24");
  EXPECT_EQ(p.watchdog_field.target, InputTarget::kIntRegister);
  EXPECT_EQ(p.watchdog_field.index, 24);
  EXPECT_DOUBLE_EQ(p.watchdog_min_hz, 12.5);
  EXPECT_EQ(p.watchdog_action, WatchdogAction::kStop);
  EXPECT_EQ(p.stale_cycles, 7);
  EXPECT_DOUBLE_EQ(p.stop_decel_m_per_s2, 1.5);
}

TEST(ParseWabenchProgram, RecognisesWhatTheRunnerRenders) {
  runner::RunnerParams params;  // tool digital output: no gripper feedback
  params.watchdog_hz = 250;
  params.stale_cycles = 3;
  params.safety.stop_decel_m_per_s2 = 2.5;
  const std::string text = runner::render_robot_program(params);
  ASSERT_NE(text.find(runner::kProgramSignature), std::string::npos);
  const ProgramParse parse = parse_wabench_program(text);
  ASSERT_TRUE(parse.program.has_value()) << parse.error;
  EXPECT_DOUBLE_EQ(parse.program->watchdog_min_hz, 250.0);
  EXPECT_EQ(parse.program->stale_cycles, 3);
  EXPECT_DOUBLE_EQ(parse.program->stop_decel_m_per_s2, 2.5);
  EXPECT_FALSE(parse.program->gripper_feedback);
  EXPECT_DOUBLE_EQ(parse.program->constant_width_m, -1.0);

  // Without feedback the status registers hold the script's constants, whatever the gripper does.
  RegisterProgram program(*parse.program);
  RecordingBackend backend;
  InputRegisters in;
  RobotSnapshot previous;
  previous.gripper_moving = true;
  previous.gripper_width_m = 0.1;
  RegisterBank out;
  program.step(in, previous, backend, out);
  EXPECT_EQ(out.int_registers[runner::kGripperStatusRegister], 0);
  EXPECT_DOUBLE_EQ(out.double_registers[runner::kGripperWidthRegister], -1.0);
}

// The URCap program reports the gripper and drives it from the registers; the robotiq_socket
// program neither (the runner drives the gripper over the URCap's server), so a close request
// in the registers must not reach the simulated gripper.
TEST(ParseWabenchProgram, RecognisesTheRobotiqRenderings) {
  runner::RunnerParams params;
  params.gripper.interface = runner::GripperInterface::kRobotiqUrcap;
  params.gripper.urcap_preamble_file =
      std::string(WABENCH_URSCRIPT_DIR) + "/virtual_robotiq_preamble.script";
  ProgramParse parse = parse_wabench_program(runner::render_robot_program(params));
  ASSERT_TRUE(parse.program.has_value()) << parse.error;
  EXPECT_TRUE(parse.program->gripper_feedback);
  EXPECT_TRUE(parse.program->gripper_commanded);

  params.gripper.interface = runner::GripperInterface::kRobotiqSocket;
  parse = parse_wabench_program(runner::render_robot_program(params));
  ASSERT_TRUE(parse.program.has_value()) << parse.error;
  EXPECT_FALSE(parse.program->gripper_feedback);
  EXPECT_FALSE(parse.program->gripper_commanded);
  EXPECT_DOUBLE_EQ(parse.program->constant_width_m, -1.0);

  RegisterProgram program(*parse.program);
  RecordingBackend backend;
  InputRegisters in;
  in.values.int_registers[runner::kGripperCloseRegister] = 1;
  RobotSnapshot previous;
  RegisterBank out;
  program.step(in, previous, backend, out);
  program.step(in, previous, backend, out);
  EXPECT_EQ(backend.gripper_calls, 0);
  EXPECT_EQ(out.int_registers[runner::kGripperStatusRegister], 0);
}

TEST(ParseWabenchProgram, IndentationDoesNotMatter) {
  // URScript blocks are closed by `end`, not by indentation.
  std::string text = wabench_script();
  text = replace_all(text, "\n  ", "\n");
  const ProgramParse parse = parse_wabench_program(text);
  EXPECT_TRUE(parse.program.has_value()) << parse.error;
}

TEST(ParseWabenchProgram, RefusesEverythingElseWithAReason) {
  struct Case {
    std::string text;
    std::string reason;
  };
  const std::string good = wabench_script();
  const Case cases[] = {
      {test::raw_wabench_script(), "unfilled placeholder {{GRIPPER_PREAMBLE}}"},
      {"def other():\n  textmsg(\"hi\")\nend\n", "found 'def other()'"},
      {"movej([0,0,0,0,0,0])\n", "before any def"},
      {"", "no 'def wabench_speedl():' block"},
      {good.substr(0, good.rfind("\nend")) + "\n", "not closed"},
      {good + "textmsg(\"extra\")\n", "after the wabench_speedl block's end"},
      // UR's layout: the def in column 1 first, its end last.
      {"# a header comment\n" + good, "a comment before 'def wabench_speedl():'"},
      {good + "wabench_speedl()\n", "'wabench_speedl()' after the wabench_speedl block's end"},
      {good + "# a trailing comment\n", "after the wabench_speedl block's end"},
      {"  " + good, "indented: expected it in column 1"},
      {replace_all(good, "\"stop\")", "\"explode\")"), "action 'explode'"},
      {replace_all(good, "rtde_set_watchdog(\"input_int_register_24\"",
                   "rtde_set_watchdog(\"speed_slider_mask\""),
       "not an input int or double register"},
      {replace_all(good, "stale_cycles < 50", "stale_cycles < 2.5"), "not a positive integer"},
      {replace_all(good, "stopl(2.0)", "stopl(-1)"), "not a positive number"},
      {replace_all(good, "rtde_set_watchdog", "# rtde_set_watchdog"), "no rtde_set_watchdog"},
  };
  for (const Case& c : cases) {
    const ProgramParse parse = parse_wabench_program(c.text);
    EXPECT_FALSE(parse.program.has_value()) << c.reason;
    EXPECT_NE(parse.error.find(c.reason), std::string::npos)
        << "expected '" << c.reason << "' in '" << parse.error << "'";
  }
}

// A call after the def's end, as older clients send it, is a program of its own: the controller
// would run the def and then fail on the call; the virtual UR5e refuses it.
TEST(ScriptAssembler, ACallAfterTheEndIsAProgramOfItsOwnAndRefused) {
  const std::string program = wabench_script();
  ScriptAssembler assembler;
  assembler.feed(program + "wabench_speedl()\n");
  const auto first = assembler.next_program();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, program);
  const auto second = assembler.next_program();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(*second, "wabench_speedl()\n");
  EXPECT_NE(parse_wabench_program(*second).error.find("before any def"), std::string::npos);
  EXPECT_FALSE(assembler.next_program().has_value());
}

TEST(ScriptAssembler, CutsAStreamFedByteByByteIntoPrograms) {
  const std::string program = wabench_script();
  const std::string stream = program + "\n" + program;  // two uploads on one connection
  ScriptAssembler assembler;
  std::vector<std::string> got;
  for (const char c : stream) {
    assembler.feed(std::string_view(&c, 1));
    while (auto p = assembler.next_program()) got.push_back(*p);
  }
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0], program);
  EXPECT_TRUE(parse_wabench_program(got[1]).program.has_value());
  EXPECT_EQ(assembler.take_rest(), "");
}

// As the controller takes it: a def is a program once its end has arrived, without a call; a
// statement after it is one of its own; a block still open waits for its end.
TEST(ScriptAssembler, ADefIsWholeAtItsEndAndAStatementAfterItIsItsOwn) {
  const std::string block = "def foo():\n  textmsg(\"x\")\nend\n";
  ScriptAssembler assembler;
  assembler.feed(block + "textmsg(\"y\")\ndef bar():\n  textmsg(\"z\")\n");
  EXPECT_EQ(assembler.next_program(), block);
  EXPECT_EQ(assembler.next_program(), "textmsg(\"y\")\n");
  EXPECT_FALSE(assembler.next_program().has_value());
  EXPECT_EQ(assembler.take_rest(), "def bar():\n  textmsg(\"z\")\n");
}

// Drives a RegisterProgram cycle by cycle as the server does.
struct ProgramRig {
  explicit ProgramRig(const std::string& script = wabench_script("10", "5"))
      : program(*parse_wabench_program(script).program) {}

  ProgramEvent cycle(std::int32_t counter, std::int32_t mode, double vx = 0.0) {
    set_int(runner::kCounterRegister, counter);
    set_int(runner::kModeRegister, mode);
    in.values.double_registers[runner::kTwistRegister0] = vx;
    in.values.double_registers[runner::kAccelRegister] = 1.25;
    return step();
  }
  ProgramEvent step() {
    const ProgramEvent e = program.step(in, previous, backend, out);
    backend.step_cycle();
    return e;
  }
  void set_int(int reg, std::int32_t v) {
    in.values.int_registers[static_cast<std::size_t>(reg)] = v;
    ++in.int_updates[static_cast<std::size_t>(reg)];
  }
  std::int32_t out_int(int reg) const { return out.int_registers[static_cast<std::size_t>(reg)]; }

  RegisterProgram program;
  RecordingBackend backend;
  InputRegisters in;
  RobotSnapshot previous;  // at rest unless a test sets a speed
  RegisterBank out;
};

TEST(RegisterProgram, EchoesTheCounterAndRunsSpeedlFromTheRegisters) {
  ProgramRig rig;
  for (std::int32_t k = 1; k <= 20; ++k) {
    ASSERT_EQ(rig.cycle(k, 1, 0.05), ProgramEvent::kRunning);
    EXPECT_EQ(rig.out_int(runner::kEchoRegister), k);
  }
  EXPECT_EQ(rig.out_int(runner::kProgramStateRegister), 1);
  EXPECT_FALSE(rig.backend.stopped);
  EXPECT_DOUBLE_EQ(rig.backend.twist[0], 0.05);
  EXPECT_DOUBLE_EQ(rig.backend.accel, 1.25);
}

TEST(RegisterProgram, AStaleCounterStopsAfterStaleCycles) {
  ProgramRig rig;  // stale_cycles 5
  rig.cycle(1, 1, 0.05);
  rig.cycle(2, 1, 0.05);
  int moving = 0;
  // The counter stays at 2 (updates keep arriving, so the watchdog stays quiet).
  while (!rig.backend.stopped && moving < 100) {
    rig.cycle(2, 1, 0.05);
    ++moving;
  }
  EXPECT_EQ(moving, 5) << "speedl for stale counts 1..4, stopl at 5";
  // At rest already: stopl() returns in the next cycle and the state becomes 2.
  rig.cycle(2, 1, 0.05);
  EXPECT_EQ(rig.out_int(runner::kProgramStateRegister), 2);
  rig.cycle(3, 1, 0.05);  // a fresh counter moves again
  EXPECT_FALSE(rig.backend.stopped);
  EXPECT_EQ(rig.out_int(runner::kProgramStateRegister), 1);
}

TEST(RegisterProgram, StoplBlocksTheLoopUntilTheToolIsAtRest) {
  ProgramRig rig;
  rig.cycle(1, 1, 0.05);
  rig.previous.actual_tcp_speed_base[0] = 0.05;  // still moving
  rig.cycle(2, 0);                               // mode 0: stopl
  EXPECT_TRUE(rig.backend.stopped);
  EXPECT_DOUBLE_EQ(rig.backend.decel, 2.0);
  for (std::int32_t k = 3; k < 10; ++k) {
    rig.cycle(k, 1, 0.05);
    EXPECT_EQ(rig.out_int(runner::kEchoRegister), 2) << "the echo waits for stopl()";
    EXPECT_TRUE(rig.backend.stopped);
  }
  rig.previous.actual_tcp_speed_base.setZero();
  rig.cycle(10, 1, 0.05);
  EXPECT_EQ(rig.out_int(runner::kEchoRegister), 10);
  EXPECT_FALSE(rig.backend.stopped);
}

TEST(RegisterProgram, Mode2StopsThenEnds) {
  ProgramRig rig;
  rig.cycle(1, 1, 0.05);
  rig.previous.actual_tcp_speed_base[0] = 0.01;
  EXPECT_EQ(rig.cycle(2, 2), ProgramEvent::kRunning);
  EXPECT_TRUE(rig.backend.stopped);
  EXPECT_EQ(rig.cycle(3, 2), ProgramEvent::kRunning);  // still braking
  rig.previous.actual_tcp_speed_base.setZero();
  EXPECT_EQ(rig.cycle(4, 2), ProgramEvent::kEnded);
  EXPECT_EQ(rig.out_int(runner::kProgramStateRegister), 3);
}

TEST(RegisterProgram, ACloseRegisterChangeCommandsTheGripperOnce) {
  ProgramRig rig;
  rig.in.values.double_registers[runner::kGripForceRegister] = 40.0;
  rig.in.values.double_registers[runner::kFingerSpeedRegister] = 0.05;
  rig.set_int(runner::kGripperCloseRegister, 1);
  for (std::int32_t k = 1; k <= 3; ++k) rig.cycle(k, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 1);
  EXPECT_TRUE(rig.backend.gripper_close);
  EXPECT_DOUBLE_EQ(rig.backend.grip_force_N, 40.0);
  EXPECT_DOUBLE_EQ(rig.backend.finger_speed, 0.05);
  rig.set_int(runner::kGripperCloseRegister, 0);
  rig.cycle(4, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 2);
  EXPECT_FALSE(rig.backend.gripper_close);

  rig.previous.gripper_moving = true;
  rig.previous.gripper_object_detected = true;
  rig.previous.gripper_width_m = 0.042;
  rig.cycle(5, 1);
  EXPECT_EQ(rig.out_int(runner::kGripperStatusRegister), 3);
  EXPECT_DOUBLE_EQ(rig.out.double_registers[runner::kGripperWidthRegister], 0.042);
}

// The script calls the gripper again when the force or speed register changes while closed;
// open, a new force waits for the next close.
TEST(RegisterProgram, ANewForceWhileClosedCommandsTheGripperAgain) {
  ProgramRig rig;
  ASSERT_TRUE(rig.program.program().gripper_regrip);
  auto& doubles = rig.in.values.double_registers;
  doubles[runner::kGripForceRegister] = 60.0;
  doubles[runner::kFingerSpeedRegister] = 0.05;
  rig.cycle(1, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 0);
  doubles[runner::kGripForceRegister] = 70.0;  // open: not a request
  rig.cycle(2, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 0);
  rig.set_int(runner::kGripperCloseRegister, 1);
  for (std::int32_t k = 3; k <= 5; ++k) rig.cycle(k, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 1);
  EXPECT_DOUBLE_EQ(rig.backend.grip_force_N, 70.0);
  doubles[runner::kGripForceRegister] = 100.0;
  for (std::int32_t k = 6; k <= 8; ++k) rig.cycle(k, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 2);
  EXPECT_TRUE(rig.backend.gripper_close);
  EXPECT_DOUBLE_EQ(rig.backend.grip_force_N, 100.0);
  doubles[runner::kFingerSpeedRegister] = 0.1;
  rig.cycle(9, 1);
  EXPECT_EQ(rig.backend.gripper_calls, 3);
  EXPECT_DOUBLE_EQ(rig.backend.finger_speed, 0.1);

  // A script that calls the gripper on a change of the close register only.
  const std::string old = replace_all(
      wabench_script("10", "5"),
      " or (close_cmd and (force_cmd != gripper_force or speed_cmd != gripper_speed))", "");
  ProgramRig close_only(old);
  EXPECT_FALSE(close_only.program.program().gripper_regrip);
  close_only.in.values.double_registers[runner::kGripForceRegister] = 60.0;
  close_only.set_int(runner::kGripperCloseRegister, 1);
  close_only.cycle(1, 1);
  close_only.in.values.double_registers[runner::kGripForceRegister] = 100.0;
  close_only.cycle(2, 1);
  EXPECT_EQ(close_only.backend.gripper_calls, 1);
  EXPECT_DOUBLE_EQ(close_only.backend.grip_force_N, 60.0);
}

TEST(RegisterProgram, TheWatchdogSeesUpdatesNotValues) {
  ProgramRig rig(wabench_script("50"));  // 50 Hz: quiet for more than 20 ms = 10 cycles
  rig.cycle(1, 1, 0.05);
  // The same counter value written every cycle: updates, so the watchdog is fed (the stale
  // check stops the arm, the program keeps running).
  for (int i = 0; i < 30; ++i) ASSERT_EQ(rig.cycle(1, 1, 0.05), ProgramEvent::kRunning);
  // No writes at all: fires after 10 quiet cycles.
  int quiet = 0;
  ProgramEvent e = ProgramEvent::kRunning;
  while (e == ProgramEvent::kRunning && quiet < 100) {
    e = rig.step();
    ++quiet;
  }
  EXPECT_EQ(e, ProgramEvent::kWatchdogStopped);
  EXPECT_EQ(quiet, 11);
  EXPECT_TRUE(rig.backend.stopped);
}

}  // namespace
}  // namespace wabench::harness
