// `wabench serve --port-gripper 0` serves the Robotiq URCap's gripper socket over the Bullet
// gripper: the port is on the first stdout line beside the RTDE and script ports (whose format
// stays), and RobotiqSocketGripper activates the simulated 2F-140 and closes it fully (no block
// between the fingers at the start pose: OBJ 3 at POS 255, width 0) and opens it (POS 0, the
// 0.14 m stroke). Bounded waits only.

#include <gtest/gtest.h>

#include <csignal>
#include <regex>
#include <string>
#include <thread>

#include "process.hpp"
#include "robot/gripper/robotiq_socket_gripper.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using gripper::GripperFeedback;

const std::string kWabench = std::string(WABENCH_BIN_DIR) + "/wabench";
const std::string kConfig = std::string(WABENCH_SOURCE_DIR) + "/sweeps/virtual_ur5e.json";

bool wait_for(const gripper::RobotiqSocketGripper& g, bool (*done)(const GripperFeedback&),
              std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (done(g.state())) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

TEST(WabenchServeGripper, ServesTheUrcapSocketOverTheBulletGripper) {
  const std::string err = ::testing::TempDir() + "wabench_serve_gripper.err";
  test::Process serve({kWabench, "serve", kConfig, "--port-rtde", "0", "--port-script", "0",
                       "--port-gripper", "0", "--duration", "60"},
                      err);
  const std::string line = serve.read_line(30s);
  static const std::regex kPorts(
      R"(RTDE on 127\.0\.0\.1:(\d+), script port 127\.0\.0\.1:(\d+), gripper port 127\.0\.0\.1:(\d+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(line, m, kPorts))
      << "first line: '" << line << "'; stderr: " << serve.err();

  gripper::RobotiqSocketOptions o;
  o.host = "127.0.0.1";
  o.port = static_cast<std::uint16_t>(std::stoi(m[3].str()));
  gripper::RobotiqSocketGripper g(o);
  GripperFeedback f = g.state();
  EXPECT_EQ(f.activation_status, gripper::kStaActive);
  EXPECT_EQ(f.fault, 0);
  EXPECT_LE(f.position, 1);  // open at the start pose

  g.command(true, 60.0, 0.1);
  ASSERT_TRUE(wait_for(
      g, [](const GripperFeedback& s) { return s.commands_sent == 1 && !s.moving; }, 10s));
  f = g.state();
  EXPECT_EQ(f.object_status, gripper::kObjAtPosition);
  EXPECT_FALSE(f.object_detected);
  EXPECT_GE(f.position, 254);
  EXPECT_LT(f.width_m, 0.002);

  g.command(false, 60.0, 0.1);
  ASSERT_TRUE(wait_for(
      g, [](const GripperFeedback& s) { return s.commands_sent == 2 && !s.moving; }, 10s));
  f = g.state();
  EXPECT_EQ(f.object_status, gripper::kObjAtPosition);
  EXPECT_LE(f.position, 1);
  EXPECT_GT(f.width_m, 0.138);
  EXPECT_TRUE(f.connected);
  g.stop();

  serve.signal(SIGINT);
  EXPECT_EQ(serve.wait(30s), 0) << serve.err();
}

TEST(WabenchServeGripper, NotServedUnlessAsked) {
  const std::string err = ::testing::TempDir() + "wabench_serve_nogripper.err";
  test::Process serve(
      {kWabench, "serve", kConfig, "--port-rtde", "0", "--port-script", "0", "--duration", "60"},
      err);
  const std::string line = serve.read_line(30s);
  EXPECT_NE(line.find(", gripper port off;"), std::string::npos) << line;
  serve.signal(SIGINT);
  EXPECT_EQ(serve.wait(30s), 0) << serve.err();
}

}  // namespace
}  // namespace wabench::harness
