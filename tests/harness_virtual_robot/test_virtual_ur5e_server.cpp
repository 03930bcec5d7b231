// The virtual UR5e over loopback with the project's RtdeClient: handshake and setup replies,
// streaming at 500 Hz with a 2 ms timestamp step, the runner's script and register protocol
// moving the rigid plant, and every injected fault as the client sees it. Ports come from 0;
// waits are bounded by package counts or condition variables, never fixed sleeps.

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "harness/virtual_robot/rigid_plant_backend.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "loopback_client.hpp"
#include "robot/rtde/client.hpp"
#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/runner/register_map.hpp"
#include "script_text.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using rtde::FieldType;
using rtde::RtdeClient;
using Vector6d = std::array<double, 6>;
using Clock = std::chrono::steady_clock;

constexpr double kStep = 0.002;

// Server log lines, collected from the server's threads.
class LogSink {
 public:
  ServerLog callback() {
    return [this](const std::string& line) {
      const std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(line);
    };
  }
  bool contains(const std::string& text) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(lines_.begin(), lines_.end(),
                       [&](const std::string& l) { return l.find(text) != std::string::npos; });
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

// A rigid plant behind a running server. Declared members build in order: sink, backend, server.
struct VirtualRobot {
  explicit VirtualRobot(VirtualUr5eOptions options = {}) {
    options.log = log.callback();
    server = std::make_unique<VirtualUr5eServer>(backend, std::move(options));
  }
  LogSink log;
  RigidPlantBackend backend;
  std::unique_ptr<VirtualUr5eServer> server;
};

// A client speaking the runner's register protocol with the runner's recipes.
class Runner {
 public:
  explicit Runner(std::uint16_t port, rtde::ClientOptions options = test::loopback_client_options())
      : client_(options) {
    client_.set_log_callback([this](const rtde::TextMessage& m) { texts.push_back(m); });
    client_.connect("127.0.0.1", port);
    out_ = client_.setup_outputs(500.0, runner::output_recipe_names());
    in_ = client_.setup_inputs(runner::input_recipe_names());
    inputs_ = in_.default_values();
  }

  RtdeClient& client() { return client_; }
  void start() { client_.start(); }

  /// Next output package; fails the test (throws) if none comes within a second.
  void next() {
    if (!client_.receive(values_, 1s)) {
      throw std::runtime_error("no output package within 1 s");
    }
  }
  double number(const std::string& name) const { return std::get<double>(field(name)); }
  std::int32_t integer(const std::string& name) const {
    return std::get<std::int32_t>(field(name));
  }
  std::uint32_t word(const std::string& name) const { return std::get<std::uint32_t>(field(name)); }
  Vector6d vec6(const std::string& name) const { return std::get<Vector6d>(field(name)); }
  double timestamp() const { return number("timestamp"); }
  double speed_x() const { return vec6("actual_TCP_speed")[0]; }
  std::int32_t program_state() const { return integer("output_int_register_25"); }
  std::int32_t echo() const { return integer("output_int_register_24"); }

  /// Writes the inputs: a new counter (unless `same_counter`), mode, vx, accel.
  void send(runner::RobotMode mode, double vx = 0.0, double accel = 1.0,
            bool same_counter = false) {
    if (!same_counter) ++counter;
    inputs_[0] = counter;
    inputs_[1] = static_cast<std::int32_t>(mode);
    inputs_[3] = vx;
    inputs_[9] = accel;
    client_.send(in_, inputs_);
  }

  /// Receives and answers (as the runner does, once per package) until `done` or `limit`
  /// packages; true if `done` held.
  bool run_until(const std::function<bool()>& done, int limit, runner::RobotMode mode,
                 double vx = 0.0, bool same_counter = false) {
    for (int i = 0; i < limit; ++i) {
      next();
      if (done()) return true;
      send(mode, vx, 1.0, same_counter);
    }
    return false;
  }

  std::int32_t counter = 0;
  std::vector<rtde::TextMessage> texts;  // filled on this thread, inside receive()

 private:
  const rtde::Value& field(const std::string& name) const {
    return values_.at(*out_.index_of(name));
  }

  RtdeClient client_;
  rtde::Recipe out_;
  rtde::Recipe in_;
  std::vector<rtde::Value> values_;
  std::vector<rtde::Value> inputs_;
};

void upload(std::uint16_t port, const std::string& text) {
  rtde::TcpSocket socket = rtde::TcpSocket::connect("127.0.0.1", port, 2s);
  // URScript is ASCII; the socket API takes bytes.
  socket.send_all(rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                  2s);
}  // closing the connection ends the upload

bool has_text(const std::vector<rtde::TextMessage>& texts, const std::string& part) {
  return std::any_of(texts.begin(), texts.end(), [&](const rtde::TextMessage& m) {
    return m.message.find(part) != std::string::npos;
  });
}

// Receives one complete package on a raw socket.
std::vector<std::uint8_t> read_package(rtde::TcpSocket& socket, rtde::Framer& framer) {
  std::array<std::uint8_t, 1024> buf{};
  const Clock::time_point deadline = Clock::now() + 2s;
  while (Clock::now() < deadline) {
    if (const auto p = framer.next()) return p->to_vector();
    const std::size_t n = socket.receive(buf.data(), buf.size(), 100ms);
    framer.feed(rtde::ByteSpan(buf.data(), n));
  }
  throw std::runtime_error("no package within 2 s");
}

// Starts the runner's program and waits until it moves the plant at vx.
void start_moving(VirtualRobot& robot, Runner& r, double vx, const std::string& script) {
  r.start();
  r.next();
  r.send(runner::RobotMode::kStop);
  upload(robot.server->script_port(), script);
  ASSERT_TRUE(r.run_until([&] { return r.word("runtime_state") == 2U && r.program_state() == 1; },
                          1000, runner::RobotMode::kSpeedl, vx))
      << "the program never reported running";
  ASSERT_TRUE(r.run_until([&] { return std::abs(r.speed_x() - vx) < 1e-4; }, 500,
                          runner::RobotMode::kSpeedl, vx))
      << "actual_TCP_speed never reached the commanded " << vx << " m/s";
}

TEST(VirtualUr5eServer, HandshakeGivesVersionAndUrTypeStrings) {
  VirtualRobot robot;
  RtdeClient client(test::loopback_client_options());
  client.connect("127.0.0.1", robot.server->rtde_port());
  const rtde::ControllerVersion v = client.controller_version();
  EXPECT_EQ(v.major, 5U);
  EXPECT_EQ(v.minor, 15U);

  const rtde::Recipe out = client.setup_outputs(500.0, runner::output_recipe_names());
  ASSERT_EQ(out.size(), runner::output_recipe_names().size());
  const auto type_of = [&](const char* name) { return out.fields()[*out.index_of(name)].type; };
  EXPECT_EQ(type_of("timestamp"), FieldType::kDouble);
  EXPECT_EQ(type_of("actual_q"), FieldType::kVector6d);
  EXPECT_EQ(type_of("ft_raw_wrench"), FieldType::kVector6d);
  EXPECT_EQ(type_of("actual_tool_accelerometer"), FieldType::kVector3d);
  EXPECT_EQ(type_of("robot_mode"), FieldType::kInt32);
  EXPECT_EQ(type_of("safety_mode"), FieldType::kInt32);
  EXPECT_EQ(type_of("runtime_state"), FieldType::kUint32);
  EXPECT_EQ(type_of("speed_scaling"), FieldType::kDouble);
  EXPECT_EQ(type_of("output_int_register_24"), FieldType::kInt32);
  EXPECT_EQ(type_of("output_double_register_24"), FieldType::kDouble);

  const rtde::Recipe extra =
      client.setup_outputs(500.0, {"actual_TCP_force", "target_q", "joint_mode",
                                   "input_bit_registers0_to_31", "output_bit_register_64"});
  EXPECT_EQ(extra.fields()[0].type, FieldType::kVector6d);
  EXPECT_EQ(extra.fields()[2].type, FieldType::kVector6Int32);
  EXPECT_EQ(extra.fields()[3].type, FieldType::kUint32);
  EXPECT_EQ(extra.fields()[4].type, FieldType::kBool);

  const rtde::Recipe in = client.setup_inputs(runner::input_recipe_names());
  EXPECT_EQ(in.id(), 1);
  EXPECT_EQ(in.fields()[0].type, FieldType::kInt32);
  EXPECT_EQ(in.fields()[3].type, FieldType::kDouble);
  EXPECT_EQ(client.setup_inputs({"input_bit_register_70"}).id(), 2);
}

TEST(VirtualUr5eServer, GoldenBytesOfVersionNegotiation) {
  VirtualRobot robot;
  rtde::TcpSocket socket = rtde::TcpSocket::connect("127.0.0.1", robot.server->rtde_port(), 2s);
  rtde::Framer framer;
  const std::vector<std::uint8_t> v3{0x00, 0x05, 0x56, 0x00, 0x03};
  socket.send_all(v3, 1s);
  EXPECT_EQ(read_package(socket, framer), (std::vector<std::uint8_t>{0x00, 0x04, 0x56, 0x00}));
  const std::vector<std::uint8_t> v2{0x00, 0x05, 0x56, 0x00, 0x02};
  socket.send_all(v2, 1s);
  EXPECT_EQ(read_package(socket, framer), (std::vector<std::uint8_t>{0x00, 0x04, 0x56, 0x01}));
  const std::vector<std::uint8_t> start{0x00, 0x03, 0x53};
  socket.send_all(start, 1s);  // no output recipe yet
  EXPECT_EQ(read_package(socket, framer), (std::vector<std::uint8_t>{0x00, 0x04, 0x53, 0x00}));
}

TEST(VirtualUr5eServer, UnknownAndInjectedOutputsAreNotFound) {
  VirtualRobot robot;
  robot.server->set_output_not_found("actual_q");
  RtdeClient client(test::loopback_client_options());
  client.connect("127.0.0.1", robot.server->rtde_port());
  try {
    client.setup_outputs(500.0, {"timestamp", "no_such_field", "actual_q", "actual_qd"});
    FAIL() << "expected SetupError";
  } catch (const rtde::SetupError& e) {
    EXPECT_EQ(e.not_found(), (std::vector<std::string>{"no_such_field", "actual_q"}));
  }
  EXPECT_THROW(client.start(), rtde::RequestRefused) << "an unusable recipe cannot be started";
  robot.server->set_output_not_found("actual_q", false);
  client.setup_outputs(500.0, {"timestamp", "actual_q"});
  client.start();
  EXPECT_TRUE(client.receive(1s).has_value());
}

TEST(VirtualUr5eServer, StartIsRefusedWithoutAnOutputRecipe) {
  VirtualRobot robot;
  RtdeClient client(test::loopback_client_options());
  client.connect("127.0.0.1", robot.server->rtde_port());
  client.setup_inputs({"input_int_register_24"});
  EXPECT_THROW(client.start(), rtde::RequestRefused);
}

TEST(VirtualUr5eServer, FrequencyAbove500IsRefusedAndLowerRatesDecimate) {
  VirtualRobot robot;
  rtde::ClientOptions options = test::loopback_client_options();
  options.max_frequency_hz = 1000.0;  // let the request through to the server
  RtdeClient client(options);
  std::vector<rtde::TextMessage> texts;
  client.set_log_callback([&](const rtde::TextMessage& m) { texts.push_back(m); });
  client.connect("127.0.0.1", robot.server->rtde_port());
  EXPECT_THROW(client.setup_outputs(1000.0, {"timestamp"}), rtde::SetupError);
  EXPECT_TRUE(has_text(texts, "must be in (0, 500]"));

  client.setup_outputs(125.0, {"timestamp"});
  client.start();
  std::vector<rtde::Value> values;
  ASSERT_TRUE(client.receive(values, 1s));
  double last = std::get<double>(values[0]);
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(client.receive(values, 1s));
    const double t = std::get<double>(values[0]);
    EXPECT_NEAR(t - last, 4 * kStep, 1e-9);
    last = t;
  }
}

TEST(VirtualUr5eServer, InputsAreInUseForTheFieldbusAnotherClientOrOnRequest) {
  VirtualUr5eOptions options;
  options.fieldbus_owns_low_registers = true;
  VirtualRobot robot(options);
  robot.server->set_input_in_use("input_double_register_40");
  auto first = std::make_unique<RtdeClient>(test::loopback_client_options());
  first->connect("127.0.0.1", robot.server->rtde_port());
  try {
    first->setup_inputs({"input_int_register_3", "input_int_register_24", "no_such_input",
                         "input_double_register_40"});
    FAIL() << "expected SetupError";
  } catch (const rtde::SetupError& e) {
    EXPECT_EQ(e.in_use(),
              (std::vector<std::string>{"input_int_register_3", "input_double_register_40"}));
    EXPECT_EQ(e.not_found(), (std::vector<std::string>{"no_such_input"}));
  }
  first->setup_inputs(runner::input_recipe_names());
  first->setup_inputs({"input_int_register_24"});  // its own register: fine

  RtdeClient second(test::loopback_client_options());
  second.connect("127.0.0.1", robot.server->rtde_port());
  try {
    second.setup_inputs({"input_int_register_24", "input_int_register_30"});
    FAIL() << "expected SetupError";
  } catch (const rtde::SetupError& e) {
    EXPECT_EQ(e.in_use(), (std::vector<std::string>{"input_int_register_24"}));
  }
  first.reset();  // disconnects: its registers become free
  ASSERT_TRUE(
      robot.server->wait_until([](const ServerStats& s) { return s.rtde_clients == 1; }, 2s));
  EXPECT_NO_THROW(second.setup_inputs({"input_int_register_24"}));
}

// Connect, claim the runner's inputs, disconnect, at once again: a closed connection's registers
// are free by the time its client can connect again, without waiting for the server.
TEST(VirtualUr5eServer, QuickReconnectsFindTheirInputsFree) {
  VirtualRobot robot;
  const Clock::time_point deadline = Clock::now() + 30s;
  int in_use = 0;
  int cycles = 0;
  for (; cycles < 100 && Clock::now() < deadline; ++cycles) {
    RtdeClient client(test::loopback_client_options());
    client.connect("127.0.0.1", robot.server->rtde_port());
    try {
      client.setup_inputs(runner::input_recipe_names());
    } catch (const rtde::SetupError& e) {
      ++in_use;
      ADD_FAILURE() << "reconnect " << cycles << ": " << e.what();
    }
    client.disconnect();
  }
  EXPECT_EQ(cycles, 100) << "100 reconnects took more than 30 s";
  EXPECT_EQ(in_use, 0);
}

// The same when the server closes the connection: the client sees the close only after the
// session's registers were released.
TEST(VirtualUr5eServer, AfterAServerCloseTheRegistersAreFreeAtOnce) {
  VirtualRobot robot;
  for (int i = 0; i < 20; ++i) {
    RtdeClient client(test::loopback_client_options());
    client.connect("127.0.0.1", robot.server->rtde_port());
    client.setup_outputs(500.0, {"timestamp"});  // not started: nothing but the close arrives
    ASSERT_NO_THROW(client.setup_inputs(runner::input_recipe_names())) << "reconnect " << i;
    robot.server->disconnect_clients();
    std::vector<rtde::Value> values;
    EXPECT_THROW(client.receive(values, 2s), rtde::SocketError);  // the close, seen
  }
}

// A busy port is reported under its own name, not as an RTDE socket failure.
TEST(VirtualUr5eServer, ABusyPortIsNamedInTheError) {
  const rtde::TcpListener taken = rtde::TcpListener::bind_loopback();
  const std::string address = "127.0.0.1:" + std::to_string(taken.port());
  RigidPlantBackend backend;
  for (const bool script : {true, false}) {
    VirtualUr5eOptions options;
    (script ? options.script_port : options.rtde_port) = taken.port();
    const std::string expected = (script ? "script port " : "RTDE port ") + address + ": ";
    try {
      VirtualUr5eServer server(backend, options);
      ADD_FAILURE() << expected << "was bound twice";
    } catch (const std::system_error& e) {
      EXPECT_EQ(e.code(), std::errc::address_in_use) << e.what();
      EXPECT_EQ(std::string(e.what()), expected + std::strerror(EADDRINUSE));
    }
  }
}

TEST(VirtualUr5eServer, TimestampsStepByExactly2ms) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  r.start();
  r.next();
  double last = r.timestamp();
  for (int i = 0; i < 200; ++i) {
    r.next();
    ASSERT_NEAR(r.timestamp() - last, kStep, 1e-9) << "package " << i;
    last = r.timestamp();
  }
  EXPECT_EQ(r.integer("robot_mode"), 7);
  EXPECT_EQ(r.integer("safety_mode"), 1);
  EXPECT_EQ(r.word("runtime_state"), 1U) << "no program yet";
  EXPECT_EQ(r.number("speed_scaling"), 1.0);
}

TEST(VirtualUr5eServer, PackagesArriveAtAbout500Hz) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  r.start();
  r.next();
  const Clock::time_point t0 = Clock::now();
  int count = 0;
  while (Clock::now() - t0 < 500ms) {
    r.next();
    ++count;
  }
  // 250 expected; the bounds only catch a wrong rate, not scheduling jitter.
  EXPECT_GT(count, 150);
  EXPECT_LT(count, 350);
}

TEST(VirtualUr5eServer, RunnerScriptMovesThePlantAndEchoesTheCounter) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  start_moving(robot, r, 0.05, test::wabench_script());
  EXPECT_EQ(robot.server->stats().program, ProgramStatus::kRunning);
  EXPECT_EQ(robot.server->stats().programs_started, 1);
  // The echo trails the counter by the register round trip (a few cycles).
  for (int i = 0; i < 20; ++i) {
    r.next();
    EXPECT_LE(r.echo(), r.counter);
    EXPECT_GE(r.echo(), r.counter - 10);
    r.send(runner::RobotMode::kSpeedl, 0.05);
  }
  const double x0 = r.vec6("actual_TCP_pose")[0];
  r.run_until([] { return false; }, 50, runner::RobotMode::kSpeedl, 0.05);
  EXPECT_NEAR(r.vec6("actual_TCP_pose")[0] - x0, 0.05 * 50 * kStep, 0.05 * 5 * kStep);

  // Mode 2: stop, then the program ends (state 3, runtime_state stopped).
  ASSERT_TRUE(r.run_until([&] { return r.program_state() == 3; }, 500, runner::RobotMode::kExit));
  EXPECT_LT(std::abs(r.speed_x()), 1e-4);
  r.next();
  EXPECT_EQ(r.word("runtime_state"), 1U);
  EXPECT_TRUE(robot.server->wait_until(
      [](const ServerStats& s) { return s.program == ProgramStatus::kEnded; }, 1s));
}

TEST(VirtualUr5eServer, AStaleCounterStopsTheArmAndAFreshOneResumes) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  start_moving(robot, r, 0.05, test::wabench_script("10", "5", "2.0"));
  // Still writing every cycle (the watchdog is fed) but the counter no longer changes.
  ASSERT_TRUE(r.run_until([&] { return r.program_state() == 2; }, 500, runner::RobotMode::kSpeedl,
                          0.05, true));
  EXPECT_LT(std::abs(r.speed_x()), 1e-4) << "state 2 is written once stopl() has returned";
  ASSERT_TRUE(r.run_until([&] { return r.program_state() == 1 && r.speed_x() > 0.04; }, 500,
                          runner::RobotMode::kSpeedl, 0.05));
}

TEST(VirtualUr5eServer, TheWatchdogStopsTheProgramWhenTheClientGoesQuiet) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  start_moving(robot, r, 0.05, test::wabench_script("10", "1000", "2.0"));
  // No more input packages: after 100 ms without an update the program stops.
  int packages = 0;
  while (r.word("runtime_state") != 1U && packages < 1000) {
    r.next();
    ++packages;
  }
  EXPECT_EQ(r.word("runtime_state"), 1U);
  EXPECT_GE(packages, 45) << "fired before 1 / 10 Hz";
  EXPECT_TRUE(has_text(r.texts, "watchdog"));
  EXPECT_EQ(robot.server->stats().program, ProgramStatus::kWatchdogStopped);
  ASSERT_TRUE(r.run_until([&] { return std::abs(r.speed_x()) < 1e-4; }, 500,
                          runner::RobotMode::kSpeedl, 0.05));
}

TEST(VirtualUr5eServer, AnyOtherScriptIsRefusedAndStopsTheRunningOne) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  start_moving(robot, r, 0.05, test::wabench_script());
  upload(robot.server->script_port(), "def other():\n  movej([0, 0, 0, 0, 0, 0])\nend\n");
  ASSERT_TRUE(r.run_until([&] { return has_text(r.texts, "refused"); }, 1000,
                          runner::RobotMode::kSpeedl, 0.05));
  EXPECT_TRUE(has_text(r.texts, "found 'def other()'"));
  EXPECT_TRUE(robot.log.contains("script refused"));
  ASSERT_TRUE(
      r.run_until([&] { return r.word("runtime_state") == 1U && std::abs(r.speed_x()) < 1e-4; },
                  500, runner::RobotMode::kSpeedl, 0.05));
  const ServerStats stats = robot.server->stats();
  EXPECT_EQ(stats.programs_refused, 1);
  EXPECT_EQ(stats.program, ProgramStatus::kNone);
}

TEST(VirtualUr5eServer, DroppedPackagesShowAsTimestampGaps) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  r.start();
  r.next();
  robot.server->drop_next_packages(5);
  std::vector<double> steps;
  double last = r.timestamp();
  for (int i = 0; i < 50; ++i) {
    r.next();
    steps.push_back(r.timestamp() - last);
    last = r.timestamp();
  }
  const auto gaps = std::count_if(steps.begin(), steps.end(),
                                  [](double d) { return std::abs(d - kStep) > 1e-9; });
  EXPECT_EQ(gaps, 1);
  EXPECT_NEAR(*std::max_element(steps.begin(), steps.end()), 6 * kStep, 1e-9);
  EXPECT_EQ(robot.server->stats().packages_dropped, 5);
}

TEST(VirtualUr5eServer, DelayedPackagesArriveLateButInOrder) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  r.start();
  r.next();
  robot.server->delay_next_packages(100ms, 1);
  double last_t = r.timestamp();
  Clock::time_point last_arrival = Clock::now();
  Clock::duration longest{};
  for (int i = 0; i < 150; ++i) {
    r.next();
    const Clock::time_point now = Clock::now();
    longest = std::max(longest, now - last_arrival);
    last_arrival = now;
    ASSERT_NEAR(r.timestamp() - last_t, kStep, 1e-9) << "nothing is lost, only late";
    last_t = r.timestamp();
  }
  EXPECT_GE(longest, 90ms);
}

TEST(VirtualUr5eServer, DisconnectMakesTheClientsReceiveThrow) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  r.start();
  r.next();
  robot.server->disconnect_clients();
  EXPECT_THROW(
      {
        for (int i = 0; i < 1000; ++i) r.next();  // what was in flight, then the close
      },
      rtde::SocketError);
  EXPECT_TRUE(
      robot.server->wait_until([](const ServerStats& s) { return s.rtde_clients == 0; }, 2s));
  Runner again(robot.server->rtde_port());  // the robot still accepts clients
  again.start();
  EXPECT_NO_THROW(again.next());
}

TEST(VirtualUr5eServer, ProtectiveStopReportsSafetyMode3AndBrakesThePlant) {
  VirtualRobot robot;
  Runner r(robot.server->rtde_port());
  start_moving(robot, r, 0.05, test::wabench_script());
  robot.server->protective_stop();
  ASSERT_TRUE(r.run_until([&] { return r.integer("safety_mode") == 3; }, 500,
                          runner::RobotMode::kSpeedl, 0.05));
  EXPECT_EQ(r.word("runtime_state"), 4U) << "the program is paused";
  // The client keeps commanding 0.05 m/s; the arm decelerates regardless.
  double previous = r.speed_x();
  int packages = 0;
  while (std::abs(r.speed_x()) > 1e-4 && packages < 200) {
    r.next();
    r.send(runner::RobotMode::kSpeedl, 0.05);
    EXPECT_LE(r.speed_x(), previous + 1e-12);
    previous = r.speed_x();
    ++packages;
  }
  EXPECT_LT(packages, 100) << "a protective stop brakes within tens of ms";
  EXPECT_TRUE(robot.server->stats().protective_stop);

  robot.server->clear_protective_stop();
  ASSERT_TRUE(
      r.run_until([&] { return r.integer("safety_mode") == 1 && r.word("runtime_state") == 2U; },
                  500, runner::RobotMode::kSpeedl, 0.05));
  ASSERT_TRUE(
      r.run_until([&] { return r.speed_x() > 0.04; }, 500, runner::RobotMode::kSpeedl, 0.05))
      << "the resumed program moves again";
}

TEST(VirtualUr5eServer, PauseStopsTheStreamAndTwoClientsStreamAtOnce) {
  VirtualRobot robot;
  Runner a(robot.server->rtde_port());
  RtdeClient b(test::loopback_client_options());
  b.connect("127.0.0.1", robot.server->rtde_port());
  b.setup_outputs(500.0, {"timestamp", "input_int_register_24"});
  a.start();
  b.start();
  std::vector<rtde::Value> values;
  a.next();
  a.send(runner::RobotMode::kStop);
  // b reads a's counter back through the input registers.
  bool seen = false;
  for (int i = 0; i < 100 && !seen; ++i) {
    ASSERT_TRUE(b.receive(values, 1s));
    seen = std::get<std::int32_t>(values[1]) == a.counter;
  }
  EXPECT_TRUE(seen);
  b.pause();
  a.next();
  EXPECT_TRUE(
      robot.server->wait_until([](const ServerStats& s) { return s.streaming_clients == 1; }, 1s));
}

}  // namespace
}  // namespace wabench::harness
