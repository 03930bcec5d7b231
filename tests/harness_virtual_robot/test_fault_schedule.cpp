// `wabench serve --fault`: the spec parser (every form, clear errors) and the schedule firing on
// a running server at the right robot time after the program started.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "harness/virtual_robot/fault_schedule.hpp"
#include "harness/virtual_robot/rigid_plant_backend.hpp"
#include "robot/rtde/socket.hpp"
#include "script_text.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;

TEST(FaultSchedule, ParsesEveryForm) {
  ScheduledFault f = parse_fault("protective_stop@2.5");
  EXPECT_EQ(f.kind, FaultKind::kProtectiveStop);
  EXPECT_EQ(f.after_program_start_s, 2.5);
  f = parse_fault("drop:7@1");
  EXPECT_EQ(f.kind, FaultKind::kDropPackages);
  EXPECT_EQ(f.count, 7);
  f = parse_fault("delay:30@0");
  EXPECT_EQ(f.kind, FaultKind::kDelayPackages);
  EXPECT_EQ(f.delay, 30ms);
  EXPECT_EQ(f.count, 1);
  f = parse_fault("delay:30:4@0.5");
  EXPECT_EQ(f.count, 4);
  f = parse_fault("disconnect@3");
  EXPECT_EQ(f.kind, FaultKind::kDisconnect);
  EXPECT_EQ(f.spec, "disconnect@3");
}

TEST(FaultSchedule, BadSpecsNameTheSpecAndWhatIsWrong) {
  const auto message = [](const std::string& spec) {
    try {
      parse_fault(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("protective_stop").find("no '@T'"), std::string::npos);
  EXPECT_NE(message("drop@1").find("unknown fault 'drop'"), std::string::npos);
  EXPECT_NE(message("drop:0@1").find("package count '0'"), std::string::npos);
  EXPECT_NE(message("drop:x@1").find("package count 'x'"), std::string::npos);
  EXPECT_NE(message("delay:5:1:2@1").find("unknown fault"), std::string::npos);
  EXPECT_NE(message("explode@1").find("'explode@1'"), std::string::npos);
  EXPECT_NE(message("disconnect@-1").find("time '-1'"), std::string::npos);
  EXPECT_NE(message("disconnect@soon").find("time 'soon'"), std::string::npos);
}

TEST(FaultSchedule, FiresAtItsTimeAfterTheProgramStarted) {
  RigidPlantBackend backend;
  FaultSchedule schedule({parse_fault("protective_stop@0.2")});
  std::atomic<VirtualUr5eServer*> running{nullptr};
  std::atomic<double> pstop_at{-1.0};
  VirtualUr5eOptions options;
  options.log = [](const std::string&) {};
  options.on_cycle = [&](const CycleRecord& r) {
    if (r.protective_stop && pstop_at.load() < 0.0) pstop_at.store(r.timestamp_s);
    if (VirtualUr5eServer* s = running.load()) schedule.on_cycle(r, *s, {});
  };
  VirtualUr5eServer server(backend, options);
  running.store(&server);
  // A 1 Hz watchdog keeps the program running without a client for this test.
  const std::string script = test::wabench_script("1");
  {
    rtde::TcpSocket socket = rtde::TcpSocket::connect("127.0.0.1", server.script_port(), 2s);
    socket.send_all(
        rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(script.data()), script.size()), 2s);
  }
  ASSERT_TRUE(server.wait_until([](const ServerStats& s) { return s.protective_stop; }, 5s));
  // The stats can show the stop before the observer has seen that cycle: wait for it too.
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (pstop_at.load() < 0.0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(1ms);
  ASSERT_GE(pstop_at.load(), 0.0) << "the observer never saw the protective stop";
  EXPECT_TRUE(schedule.all_fired());
  ASSERT_GE(schedule.program_start_s(), 0.0);
  // Requested in the cycle 0.2 s after the start, in effect from the next one.
  const double after = pstop_at.load() - schedule.program_start_s();
  EXPECT_GE(after, 0.2 - 1e-9);
  EXPECT_LE(after, 0.2 + 2 * kCyclePeriod_s + 1e-9);
  running.store(nullptr);
  server.stop();
}

}  // namespace
}  // namespace wabench::harness
