// The trace recorder: rows pushed from one thread come out whole and in order on the writer
// thread; a full ring refuses the row (the runner stops) and a write error is reported.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <string>
#include <thread>

#include "robot/trace/csv.hpp"
#include "robot/trace/trace_recorder.hpp"

namespace tr = wabench::trace;
namespace ctl = wabench::controller;

namespace {

ctl::ControllerInput at(double t) {
  ctl::ControllerInput in;
  in.timestamp_s = t;
  return in;
}

}  // namespace

TEST(TraceRecorder, WritesEveryPushedRowInOrder) {
  const std::string path = testing::TempDir() + "recorder_order.csv";
  const ctl::ControllerOutput out;
  const tr::RobotStatus robot;
  {
    tr::TraceRecorder recorder(path, 64, std::chrono::milliseconds(1));
    EXPECT_EQ(recorder.capacity(), 64u);
    for (int k = 0; k < 5000; ++k) {
      // The writer drains as the loop fills: 5000 rows through a ring of 64.
      while (!recorder.push(at(0.002 * k), out, robot)) std::this_thread::yield();
    }
    recorder.flush();
    EXPECT_FALSE(recorder.failed());
    EXPECT_LE(recorder.high_water(), 64u);
  }
  const tr::CsvTable t = tr::read_csv(path);
  ASSERT_EQ(t.rows.size(), 5000u);
  EXPECT_EQ(t.dropped_rows, 0);
  EXPECT_EQ(t.header, tr::trace_header());
  const std::size_t ts = t.column("timestamp_s");
  for (std::size_t k = 0; k < t.rows.size(); ++k)
    ASSERT_EQ(std::stod(t.rows[k][ts]), 0.002 * static_cast<double>(k)) << "row " << k;
}

// timings.csv beside the trace: one row per trace row, from the row's CycleStamp.
TEST(TraceRecorder, WritesATimingsRowPerTraceRow) {
  const std::string path = testing::TempDir() + "recorder_trace.csv";
  const std::string timings = testing::TempDir() + "recorder_timings.csv";
  const ctl::ControllerOutput out;
  const tr::RobotStatus robot;
  {
    tr::TraceRecorder recorder(path, 64, std::chrono::milliseconds(1), timings);
    for (int k = 0; k < 300; ++k) {
      tr::CycleStamp stamp;
      stamp.cycle = k + 1;
      stamp.timestamp_s = 0.002 * k;
      stamp.gap_cycles = k == 100 ? 3 : 1;
      stamp.compute_s = 1e-5 * k;
      stamp.send_s = 2e-5 * k;
      stamp.counter_sent = k + 1;
      stamp.echoed_counter = std::max(0, k - 1);
      while (!recorder.push(at(0.002 * k), out, robot, stamp)) std::this_thread::yield();
    }
    recorder.flush();
  }
  const tr::CsvTable t = tr::read_csv(timings);
  EXPECT_EQ(t.header, tr::timings_header());
  ASSERT_EQ(t.rows.size(), tr::read_csv(path).rows.size());
  ASSERT_EQ(t.rows.size(), 300u);
  EXPECT_EQ(t.rows[100][t.column("gap_cycles")], "3");
  EXPECT_EQ(t.rows[299][t.column("cycle")], "300");
  EXPECT_EQ(std::stod(t.rows[299][t.column("send_s")]), 2e-5 * 299);
  EXPECT_EQ(t.rows[299][t.column("echoed_counter")], "298");
}

TEST(TraceRecorder, AFullRingRefusesTheRowAndKeepsTheRest) {
  const std::string path = testing::TempDir() + "recorder_full.csv";
  const ctl::ControllerOutput out;
  const tr::RobotStatus robot;
  {
    // A writer that does not wake on its own: the ring of 4 fills.
    tr::TraceRecorder recorder(path, 4, std::chrono::hours(1));
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(recorder.push(at(k), out, robot)) << k;
    EXPECT_FALSE(recorder.push(at(4), out, robot));
    EXPECT_EQ(recorder.high_water(), 4u);
    recorder.flush();
    EXPECT_TRUE(recorder.push(at(5), out, robot));
  }
  const tr::CsvTable t = tr::read_csv(path);
  ASSERT_EQ(t.rows.size(), 5u);
  EXPECT_EQ(t.rows.back()[t.column("timestamp_s")], "5");
}

TEST(TraceRecorder, AWriteErrorIsReported) {
  // /dev/full accepts the open and fails every write with ENOSPC.
  const ctl::ControllerOutput out;
  const tr::RobotStatus robot;
  try {
    tr::TraceRecorder recorder("/dev/full", 16, std::chrono::milliseconds(1));
    ADD_FAILURE() << "the header write to /dev/full succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

TEST(TraceRecorder, AWriteErrorAfterTheHeaderIsReportedThroughFailed) {
  // A file size limit a few rows past the header: the writer's write fails with EFBIG.
  const std::string path = testing::TempDir() + "recorder_limit.csv";
  const ctl::ControllerOutput out;
  const tr::RobotStatus robot;
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  bool failed = false;
  std::string error;
  {
    rlimit small = saved;
    small.rlim_cur = 20000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    tr::TraceRecorder recorder(path, 1024, std::chrono::milliseconds(1));
    for (int k = 0; k < 1000 && !recorder.failed(); ++k) {
      if (!recorder.push(at(k), out, robot)) break;
      if (k % 50 == 0) recorder.flush();
    }
    recorder.flush();
    failed = recorder.failed();
    error = recorder.error();
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(failed);
  EXPECT_NE(error.find(path), std::string::npos) << error;
}
