#pragma once
/// A trace written off the real-time thread: the control loop copies a fixed-size record into a
/// preallocated single-producer single-consumer ring (no allocation, no lock, no system call);
/// a writer thread formats the rows and writes them to the CSV file in blocks of whole rows.
///
/// A full ring is never a dropped row: push() returns false and the caller stops the run. A
/// write error is reported through failed() (and error() off the real-time thread). The
/// constructor throws std::runtime_error naming the path when the file cannot be created.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "controller/controller.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::trace {

/// When one control cycle happened (the runner's timings.csv): steady-clock durations from the
/// package's arrival.
struct CycleStamp {
  long cycle = 0;                   ///< packages received so far, this one included
  double timestamp_s = 0.0;         ///< robot timestamp of the package [s]
  long gap_cycles = 1;              ///< timestamp gap to the previous package (1: none skipped)
  double compute_s = 0.0;           ///< arrival to the controller step and checks done [s]
  double send_s = 0.0;              ///< arrival to the command package written [s]
  std::int32_t counter_sent = 0;    ///< sequence counter of that command
  std::int32_t echoed_counter = 0;  ///< counter the robot program echoed in this package
};

/// The header of timings.csv, one column per CycleStamp field.
std::vector<std::string> timings_header();

/// One trace row's sources, copied by value.
struct TraceRecord {
  controller::ControllerInput input;
  controller::ControllerOutput output;
  RobotStatus robot;
  CycleStamp stamp;
};

class TraceRecorder {
 public:
  /// Creates `path` with the trace header (and `timings_path`, unless empty, with the timings
  /// header: one row per trace row, from its CycleStamp); the ring holds `capacity` rows
  /// (rounded up to a power of two); the writer drains it every `drain_period`.
  TraceRecorder(const std::string& path, std::size_t capacity,
                std::chrono::milliseconds drain_period = std::chrono::milliseconds(10),
                const std::string& timings_path = "");
  /// Writes what is left, then joins the writer.
  ~TraceRecorder();
  TraceRecorder(const TraceRecorder&) = delete;
  TraceRecorder& operator=(const TraceRecorder&) = delete;

  /// Real-time safe: copies the row into the ring; false when the ring is full (nothing
  /// written, the row is not dropped silently: the caller must stop).
  bool push(const controller::ControllerInput& in, const controller::ControllerOutput& out,
            const RobotStatus& robot, const CycleStamp& stamp = {});
  /// Real-time safe: the writer failed (disk full, ...); see error().
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  /// Blocks until every pushed row is written (or the writer failed), then flushes.
  void flush();
  /// The writer's error text; empty while none. Not real-time safe.
  std::string error() const;

  std::size_t capacity() const { return slots_.size(); }
  /// Most rows waiting at once so far (how close the ring came to full).
  std::size_t high_water() const { return high_water_.load(std::memory_order_relaxed); }
  const std::string& path() const { return file_.path(); }

 private:
  void write_loop();
  // Formats and writes rows [tail, head); returns false on a write error.
  bool drain();

  CsvFile file_;
  std::unique_ptr<CsvFile> timings_;
  std::vector<TraceRecord> slots_;
  std::size_t mask_;
  std::atomic<std::size_t> head_{0};  // next slot the producer fills
  std::atomic<std::size_t> tail_{0};  // next slot the writer reads
  std::atomic<std::size_t> high_water_{0};
  std::atomic<bool> failed_{false};
  std::chrono::milliseconds drain_period_;
  mutable std::mutex mutex_;  // stop_, error_, the writer's wake-up
  std::condition_variable wake_;
  bool stop_ = false;
  bool flush_requested_ = false;
  std::string error_;
  TraceRowWriter row_writer_;  // writer thread only: the rows of one write
  std::string timings_block_;
  std::thread writer_;
};

}  // namespace wabench::trace
