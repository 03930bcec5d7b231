// A grip force raised while the gripper stays closed, end to end on loopback: the runner's
// GripperRequests deciding what goes out each cycle, and the virtual UR5e's Robotiq server
// receiving it, through the Robotiq socket (RobotiqSocketGripper) and through the URCap program
// the virtual UR5e executes (the registers of the runner's recipe over RTDE). A tool digital
// output sends nothing new. Ports from 0; waits bounded by package counts or time, no sleeps
// that decide an outcome.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "harness/virtual_robot/robotiq_socket_server.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "loopback_client.hpp"
#include "robot/gripper/robotiq_protocol.hpp"
#include "robot/gripper/robotiq_socket_gripper.hpp"
#include "robot/rtde/client.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/runner/gripper_requests.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/runner/robot_program.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using controller::GripperCommand;
using gripper::RegisterScale;

constexpr RegisterScale kForce{gripper::k2F140MinForce_N, gripper::k2F140MaxForce_N};
constexpr RegisterScale kSpeed{gripper::k2F140MinSpeed_m_per_s, gripper::k2F140MaxSpeed_m_per_s};
constexpr double kBlock_m = 0.04;

// Fingers that stop on a 40 mm block when closing; every gripper command is counted, with the
// force and speed of the last one. Stepped by the server's cycle thread, read by the test.
class BlockGripperBackend final : public RobotBackend {
 public:
  void step_cycle() override {
    const std::lock_guard<std::mutex> lock(mutex_);
    t_ += kCyclePeriod_s;
    const double step = 0.2 * kCyclePeriod_s;
    width_ += std::clamp(target() - width_, -step, step);
  }
  double timestamp_s() const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    return t_;
  }
  RobotSnapshot snapshot() override {
    const std::lock_guard<std::mutex> lock(mutex_);
    RobotSnapshot s;
    s.gripper_width_m = width_;
    s.gripper_moving = std::abs(width_ - target()) > 1e-9;
    s.gripper_object_detected = close_ && !s.gripper_moving;
    return s;
  }
  void command_speedl(const Vec6&, double) override {}
  void command_stop(double) override {}
  void command_gripper(bool close, double force_N, double speed_m_per_s) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    close_ = close;
    last_ = {close, force_N, speed_m_per_s};
    ++commands_;
  }

  int commands() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  GripperCommand last() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

 private:
  double target() const { return close_ ? kBlock_m : 0.14; }

  mutable std::mutex mutex_;
  double t_ = 0.0;
  double width_ = 0.14;
  bool close_ = false;
  GripperCommand last_;
  int commands_ = 0;
};

// The backend behind the Robotiq server behind a running virtual UR5e.
struct Rig {
  Rig()
      : gripper_server(backend,
                       [] {
                         RobotiqSocketServerOptions o;
                         o.activation_cycles = 5;
                         return o;
                       }()),
        server(gripper_server, [] {
          VirtualUr5eOptions o;
          o.log = [](const std::string&) {};
          return o;
        }()) {}

  // Waits until the server applied `count` go-to requests (at most `timeout`).
  bool wait_for_go_tos(long long count, std::chrono::milliseconds timeout) const {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      if (gripper_server.last_go_to().count >= count) return true;
      std::this_thread::sleep_for(1ms);
    }
    return false;
  }

  BlockGripperBackend backend;
  RobotiqSocketServer gripper_server;
  VirtualUr5eServer server;
};

// The staged lift's gripper commands: close at 60 N, then 100 N on the held object.
const GripperCommand kClose60{true, 60.0, 0.1};
const GripperCommand kClose100{true, 100.0, 0.1};

TEST(GripperRegrip, ARaisedForceReachesTheServerAsTheSameCloseOverTheSocket) {
  Rig rig;
  gripper::RobotiqSocketOptions o;
  o.host = "127.0.0.1";
  o.port = rig.gripper_server.port();
  gripper::RobotiqSocketGripper g(o);
  runner::GripperRequests requests(
      runner::can_set_grip_force(runner::GripperInterface::kRobotiqSocket));
  // What the runner's cycle does with each change (control_cycle.cpp, command_gripper()).
  const auto cycle = [&](const GripperCommand& wanted) {
    const runner::GripperChange change = requests.update(wanted);
    if (change == runner::GripperChange::kMove || change == runner::GripperChange::kRegrip)
      g.command(requests.sent().close, requests.sent().force_N, requests.sent().speed_m_per_s);
    return change;
  };

  EXPECT_EQ(cycle(kClose60), runner::GripperChange::kMove);
  ASSERT_TRUE(rig.wait_for_go_tos(1, 2000ms));
  RobotiqGoTo go = rig.gripper_server.last_go_to();
  ASSERT_TRUE(go.from_socket);
  EXPECT_EQ(gripper::format_set(go.set.data(), go.set_count), "SET POS 255 SPE 81 FOR 111 GTO 1\n");
  const Clock::time_point deadline = Clock::now() + 5000ms;
  while (!g.state().object_detected && Clock::now() < deadline) std::this_thread::sleep_for(1ms);
  ASSERT_TRUE(g.state().object_detected);
  EXPECT_EQ(cycle(kClose60), runner::GripperChange::kNone);

  EXPECT_EQ(cycle(kClose100), runner::GripperChange::kRegrip);
  ASSERT_TRUE(rig.wait_for_go_tos(2, 2000ms));
  go = rig.gripper_server.last_go_to();
  EXPECT_EQ(gripper::format_set(go.set.data(), go.set_count), "SET POS 255 SPE 81 FOR 200 GTO 1\n");
  EXPECT_EQ(go.position, 255);
  EXPECT_EQ(go.force, 200);
  // The simulated gripper got the new force on the object, through the affine map.
  const GripperCommand applied = rig.backend.last();
  EXPECT_TRUE(applied.close);
  EXPECT_DOUBLE_EQ(applied.force_N, gripper::value_from_register(200, kForce));
  EXPECT_NEAR(applied.force_N, 100.0, 0.5 * 115.0 / 255.0);
  EXPECT_DOUBLE_EQ(applied.speed_m_per_s, gripper::value_from_register(81, kSpeed));
  EXPECT_EQ(rig.backend.commands(), 2);
  EXPECT_EQ(g.state().commands_sent, 2U);
  EXPECT_EQ(g.last_error(), "");
}

// The runner's side of the register protocol: its recipes, the program uploaded to the script
// port, and each cycle the gripper registers from GripperRequests::sent(), as fill_command()
// writes them.
class RegisterRunner {
 public:
  RegisterRunner(const Rig& rig, runner::GripperInterface interface)
      : requests_(runner::can_set_grip_force(interface)), client_(test::loopback_client_options()) {
    client_.connect("127.0.0.1", rig.server.rtde_port());
    out_recipe_ = client_.setup_outputs(500.0, runner::output_recipe_names());
    in_recipe_ = client_.setup_inputs(runner::input_recipe_names());
    out_ = runner::bind_outputs(out_recipe_);
    in_ = runner::bind_inputs(in_recipe_);
    inputs_ = in_recipe_.default_values();
    client_.start();

    runner::RunnerParams params;
    params.gripper.interface = interface;
    params.gripper.urcap_preamble_file =
        std::string(WABENCH_URSCRIPT_DIR) + "/virtual_robotiq_preamble.script";
    params.stale_cycles = 50;  // loose: scheduling jitter must not stop the program here
    const std::string program = runner::render_robot_program(params);
    rtde::TcpSocket script =
        rtde::TcpSocket::connect("127.0.0.1", rig.server.script_port(), 2000ms);
    script.send_all(
        rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(program.data()), program.size()),
        2000ms);
  }

  // One package answered with `wanted` through the filter; what the filter decided.
  runner::GripperChange cycle(const GripperCommand& wanted) {
    if (!client_.receive(values_, 1s)) throw std::runtime_error("no output package within 1 s");
    const runner::GripperChange change = requests_.update(wanted);
    const GripperCommand& g = requests_.sent();
    in_.counter.set(inputs_, ++counter_);
    in_.mode.set(inputs_, static_cast<std::int32_t>(runner::RobotMode::kSpeedl));
    in_.gripper_close.set(inputs_, g.close ? 1 : 0);
    in_.grip_force.set(inputs_, g.force_N);
    in_.finger_speed.set(inputs_, g.speed_m_per_s);
    client_.send(in_recipe_, inputs_);
    return change;
  }
  // Cycles with `wanted` until `done` or `limit` packages; true if `done` held.
  bool run_until(const GripperCommand& wanted, const std::function<bool()>& done, int limit) {
    for (int i = 0; i < limit; ++i) {
      cycle(wanted);
      if (done()) return true;
    }
    return false;
  }
  bool program_running() const { return out_.program_state.get(values_) == 1; }

 private:
  runner::GripperRequests requests_;
  rtde::RtdeClient client_;
  rtde::Recipe out_recipe_;
  rtde::Recipe in_recipe_;
  runner::OutputFields out_;
  runner::InputFields in_;
  std::vector<rtde::Value> values_;
  std::vector<rtde::Value> inputs_;
  std::int32_t counter_ = 0;
};

TEST(GripperRegrip, ARaisedForceReachesTheServerThroughTheUrcapProgram) {
  Rig rig;
  RegisterRunner r(rig, runner::GripperInterface::kRobotiqUrcap);
  const GripperCommand open{false, 60.0, 0.1};
  ASSERT_TRUE(r.run_until(
      open, [&] { return r.program_running(); }, 1000));
  // A force change while open is not a request.
  r.run_until(
      {false, 80.0, 0.1}, [] { return false; }, 20);
  EXPECT_EQ(rig.gripper_server.last_go_to().count, 0);

  EXPECT_EQ(r.cycle(kClose60), runner::GripperChange::kMove);
  ASSERT_TRUE(r.run_until(
      kClose60, [&] { return rig.gripper_server.last_go_to().count >= 1; }, 500));
  RobotiqGoTo go = rig.gripper_server.last_go_to();
  EXPECT_FALSE(go.from_socket);
  EXPECT_EQ(go.position, 255);
  EXPECT_EQ(go.force, 111);  // 255 * 50 / 115 = 110.9
  EXPECT_EQ(go.speed, 81);
  // The same force for a while: nothing new.
  r.run_until(
      kClose60, [] { return false; }, 50);
  EXPECT_EQ(rig.gripper_server.last_go_to().count, 1);

  EXPECT_EQ(r.cycle(kClose100), runner::GripperChange::kRegrip);
  ASSERT_TRUE(r.run_until(
      kClose100, [&] { return rig.gripper_server.last_go_to().count >= 2; }, 500));
  go = rig.gripper_server.last_go_to();
  EXPECT_EQ(go.position, 255);
  EXPECT_EQ(go.force, 200);
  EXPECT_DOUBLE_EQ(go.force_N, 100.0);  // the program passes the register's newtons through
  EXPECT_EQ(rig.backend.last().force_N, 100.0);
  EXPECT_TRUE(rig.backend.last().close);
  r.run_until(
      kClose100, [] { return false; }, 50);
  EXPECT_EQ(rig.gripper_server.last_go_to().count, 2);
  EXPECT_EQ(rig.backend.commands(), 2);
}

TEST(GripperRegrip, AToolDigitalOutputSendsNothingNewOnAForceChange) {
  Rig rig;
  RegisterRunner r(rig, runner::GripperInterface::kToolDigitalOutput);
  ASSERT_TRUE(r.run_until(
      {false, 60.0, 0.1}, [&] { return r.program_running(); }, 1000));
  EXPECT_EQ(r.cycle(kClose60), runner::GripperChange::kMove);
  ASSERT_TRUE(r.run_until(
      kClose60, [&] { return rig.backend.commands() >= 1; }, 500));
  EXPECT_DOUBLE_EQ(rig.backend.last().force_N, 60.0);

  EXPECT_EQ(r.cycle(kClose100), runner::GripperChange::kRegripSkipped);
  EXPECT_EQ(r.cycle(kClose100), runner::GripperChange::kNone);  // skipped once, said once
  r.run_until(
      kClose100, [] { return false; }, 100);
  EXPECT_EQ(rig.backend.commands(), 1);
  EXPECT_DOUBLE_EQ(rig.backend.last().force_N, 60.0);
  EXPECT_EQ(rig.gripper_server.last_go_to().count, 1);
}

}  // namespace
}  // namespace wabench::harness
