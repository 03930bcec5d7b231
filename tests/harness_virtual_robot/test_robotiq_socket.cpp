// The Robotiq URCap socket end to end on loopback: RobotiqSocketGripper (robot/gripper) against
// the virtual UR5e's RobotiqSocketServer, stepped by a running VirtualUr5eServer. Activation,
// close on a held block (OBJ 2) and without one (OBJ 3), open, faults and a lost connection as
// the client's state reports them, setup errors naming host:port, the server's answers to raw
// requests, and no allocation in command() / state(). Ports from 0; bounded waits, no fixed
// sleeps.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <thread>

#include "allocation_counter.hpp"
#include "harness/virtual_robot/rigid_plant_backend.hpp"
#include "harness/virtual_robot/robotiq_socket_server.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "robot/gripper/robotiq_socket_gripper.hpp"
#include "robot/rtde/socket.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using gripper::GripperFeedback;
using gripper::RobotiqSocketGripper;
using gripper::RobotiqSocketOptions;

constexpr double kCount_m = 0.14 / 255.0;  // one POS step of the 2F-140 mapping

// A gripper without an object: the fingers travel at 0.2 m/s to fully open or closed.
class EmptyGripperBackend final : public RobotBackend {
 public:
  void step_cycle() override {
    t_ += kCyclePeriod_s;
    const double target = close_ ? 0.0 : 0.14;
    const double step = 0.2 * kCyclePeriod_s;
    width_ += std::clamp(target - width_, -step, step);
  }
  double timestamp_s() const override { return t_; }
  RobotSnapshot snapshot() override {
    RobotSnapshot s;
    s.gripper_width_m = width_;
    s.gripper_moving = std::abs(width_ - (close_ ? 0.0 : 0.14)) > 1e-9;
    s.gripper_object_detected = false;
    return s;
  }
  void command_speedl(const Vec6&, double) override {}
  void command_stop(double) override {}
  void command_gripper(bool close, double, double) override { close_ = close; }

 private:
  double t_ = 0.0;
  double width_ = 0.14;
  bool close_ = false;
};

// A backend behind the gripper server behind a running virtual UR5e (which steps it).
template <typename Backend>
struct Rig {
  explicit Rig(int activation_cycles = 20)
      : gripper_server(backend,
                       [&] {
                         RobotiqSocketServerOptions o;
                         o.activation_cycles = activation_cycles;
                         return o;
                       }()),
        server(gripper_server, [] {
          VirtualUr5eOptions o;
          o.log = [](const std::string&) {};
          return o;
        }()) {}

  RobotiqSocketOptions client_options() const {
    RobotiqSocketOptions o;
    o.host = "127.0.0.1";
    o.port = gripper_server.port();
    o.activation_timeout = 5000ms;
    return o;
  }

  Backend backend;
  RobotiqSocketServer gripper_server;
  VirtualUr5eServer server;
};

// Polls the client's state until `done` holds or `timeout`; every state seen goes to `check`.
bool wait_for(const RobotiqSocketGripper& g,
              const std::function<bool(const GripperFeedback&)>& done,
              std::chrono::milliseconds timeout,
              const std::function<void(const GripperFeedback&)>& check = {}) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const GripperFeedback f = g.state();
    if (check) check(f);
    if (done(f)) return true;
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

TEST(RobotiqSocket, ActivatesClosesOnAHeldBlockAndOpens) {
  Rig<RigidPlantBackend> rig;
  RobotiqSocketGripper g(rig.client_options());
  GripperFeedback f = g.state();
  EXPECT_TRUE(f.connected);
  EXPECT_EQ(f.activation_status, gripper::kStaActive);
  EXPECT_EQ(f.fault, 0);
  EXPECT_GE(f.polls, 1U);
  EXPECT_FALSE(f.moving);
  EXPECT_EQ(f.position, 0);
  EXPECT_NEAR(f.width_m, 0.14, 1e-12);
  EXPECT_LT(f.age_s, 1.0);

  // Close on the rigid plant's 40 mm block. Once the request is acknowledged, no state may say
  // "stopped without an object" before the fingers are on the block: the previous motion's
  // OBJ 3 must not be read as arrival.
  g.command(true, 60.0, 0.1);
  bool premature = false;
  ASSERT_TRUE(wait_for(
      g, [](const GripperFeedback& s) { return s.object_detected; }, 5000ms,
      [&](const GripperFeedback& s) {
        if (s.commands_sent == 1 && !s.moving && !s.object_detected) premature = true;
      }));
  EXPECT_FALSE(premature);
  f = g.state();
  EXPECT_EQ(f.object_status, gripper::kObjContactClosing);
  EXPECT_FALSE(f.moving);
  EXPECT_EQ(f.commands_sent, 1U);
  EXPECT_NEAR(f.width_m, 0.04, kCount_m);  // the block's width

  // The same command again is not resent.
  g.command(true, 60.0, 0.1);
  const std::uint64_t polls = f.polls;
  ASSERT_TRUE(wait_for(
      g, [&](const GripperFeedback& s) { return s.polls >= polls + 3; }, 2000ms));
  EXPECT_EQ(g.state().commands_sent, 1U);

  g.command(false, 60.0, 0.1);
  ASSERT_TRUE(wait_for(
      g,
      [](const GripperFeedback& s) {
        return s.commands_sent == 2 && !s.moving && s.object_status == gripper::kObjAtPosition;
      },
      5000ms));
  f = g.state();
  EXPECT_FALSE(f.object_detected);
  EXPECT_EQ(f.position, 0);
  EXPECT_NEAR(f.width_m, 0.14, 1e-12);
  EXPECT_TRUE(f.connected);
  EXPECT_EQ(g.last_error(), "");
}

TEST(RobotiqSocket, ClosesFullyWithoutAnObject) {
  Rig<EmptyGripperBackend> rig;
  RobotiqSocketGripper g(rig.client_options());
  g.command(true, 125.0, 0.25);
  ASSERT_TRUE(wait_for(
      g,
      [](const GripperFeedback& s) {
        return s.commands_sent == 1 && !s.moving && s.object_status == gripper::kObjAtPosition;
      },
      5000ms));
  const GripperFeedback f = g.state();
  EXPECT_FALSE(f.object_detected);
  EXPECT_EQ(f.position, 255);
  EXPECT_NEAR(f.width_m, 0.0, 1e-12);
}

TEST(RobotiqSocket, ReportsAFaultAndALostConnection) {
  Rig<RigidPlantBackend> rig;
  RobotiqSocketGripper g(rig.client_options());
  rig.gripper_server.inject_fault(14);  // 0x0E overcurrent
  ASSERT_TRUE(wait_for(
      g, [](const GripperFeedback& s) { return s.fault == 14; }, 2000ms));
  EXPECT_TRUE(g.state().connected);

  rig.gripper_server.disconnect_clients();
  ASSERT_TRUE(wait_for(
      g, [](const GripperFeedback& s) { return !s.connected; }, 2000ms));
  const std::string why = g.last_error();
  EXPECT_NE(why.find("127.0.0.1:" + std::to_string(rig.gripper_server.port())), std::string::npos)
      << why;
  // The last readings stay, ageing.
  const double age = g.state().age_s;
  ASSERT_TRUE(wait_for(
      g, [&](const GripperFeedback& s) { return s.age_s > age; }, 1000ms));
  EXPECT_EQ(g.state().fault, 14);
}

TEST(RobotiqSocket, SetupErrorsNameHostPortAndWhatFailed) {
  // Nothing listens on a port just released.
  std::uint16_t free_port = 0;
  {
    rtde::TcpListener l = rtde::TcpListener::bind_loopback(0);
    free_port = l.port();
  }
  RobotiqSocketOptions o;
  o.host = "127.0.0.1";
  o.port = free_port;
  try {
    RobotiqSocketGripper g(o);
    FAIL() << "connected to a closed port";
  } catch (const gripper::RobotiqSetupError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(free_port)), std::string::npos) << what;
    EXPECT_NE(what.find("cannot connect"), std::string::npos) << what;
  }

  // Activation that never completes.
  Rig<EmptyGripperBackend> slow(1000000);
  o = slow.client_options();
  o.activation_timeout = 100ms;
  try {
    RobotiqSocketGripper g(o);
    FAIL() << "activation cannot have completed";
  } catch (const gripper::RobotiqSetupError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(o.port)), std::string::npos) << what;
    EXPECT_NE(what.find("STA = 1"), std::string::npos) << what;
    EXPECT_NE(what.find("expected 3"), std::string::npos) << what;
  }

  o.host.clear();
  EXPECT_THROW(RobotiqSocketGripper{o}, std::invalid_argument);
}

// Sends `request` on `s` and returns the reply: up to its newline, or "ack" (within a second).
std::string ask(rtde::TcpSocket& s, const std::string& request) {
  s.send_all(rtde::ByteSpan{reinterpret_cast<const std::uint8_t*>(request.data()), request.size()},
             1000ms);
  std::string reply;
  std::array<std::uint8_t, 64> buf{};
  const Clock::time_point deadline = Clock::now() + 1000ms;
  while (reply != "ack" && reply.find('\n') == std::string::npos && Clock::now() < deadline) {
    const std::size_t n = s.receive_until(buf.data(), buf.size(), deadline);
    reply.append(reinterpret_cast<const char*>(buf.data()), n);
  }
  return reply;
}

TEST(RobotiqSocketServer, AnswersRawRequestsLikeTheUrcapServer) {
  Rig<EmptyGripperBackend> rig(5);
  rtde::TcpSocket s = rtde::TcpSocket::connect("127.0.0.1", rig.gripper_server.port(), 1000ms);
  EXPECT_EQ(ask(s, "GET STA\n"), "STA 0\n");
  // A move before activation: acknowledged, refused with FLT 7 (activation bit not set).
  EXPECT_EQ(ask(s, "SET POS 255 GTO 1\n"), "ack");
  EXPECT_EQ(ask(s, "GET FLT\n"), "FLT 7\n");
  // The request is echoed all the same, from the next cycle on.
  const auto poll_until = [&](const std::string& request, const std::string& expected) {
    std::string reply;
    const Clock::time_point deadline = Clock::now() + 2000ms;
    while (reply != expected && Clock::now() < deadline) reply = ask(s, request);
    return reply;
  };
  EXPECT_EQ(poll_until("GET PRE\n", "PRE 255\n"), "PRE 255\n");
  EXPECT_EQ(ask(s, "GET OBJ\n"), "OBJ 0\n");
  // Unknown commands, variables and read-only variables: "?".
  EXPECT_EQ(ask(s, "GET XYZ\n"), "?\n");
  EXPECT_EQ(ask(s, "SET OBJ 3\n"), "?\n");
  EXPECT_EQ(ask(s, "HELLO\n"), "?\n");
  // ACT 1: activating, then active; the reset clears the fault.
  EXPECT_EQ(ask(s, "SET ACT 1\n"), "ack");
  EXPECT_EQ(ask(s, "GET FLT\n"), "FLT 0\n");
  EXPECT_EQ(poll_until("GET STA\n", "STA 3\n"), "STA 3\n");
  EXPECT_GE(rig.gripper_server.requests(), 10);
}

TEST(RobotiqSocket, CommandAndStateDoNotAllocate) {
  Rig<RigidPlantBackend> rig;
  RobotiqSocketGripper g(rig.client_options());
  double width = 0.0;
  long allocations = 0;
  {
    test::CountAllocations count;
    for (int i = 0; i < 1000; ++i) {
      g.command(i % 2 == 0, 50.0, 0.1);
      width += g.state().width_m;
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(width, 0.0);
}

}  // namespace
}  // namespace wabench::harness
