#include "robot/trace/trace_recorder.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <stdexcept>

namespace wabench::trace {
namespace {

void append_timings_row(std::string& line, const CycleStamp& s) {
  append_int(line, s.cycle);
  line += ',';
  append_double(line, s.timestamp_s);
  line += ',';
  append_int(line, s.gap_cycles);
  line += ',';
  append_double(line, s.compute_s);
  line += ',';
  append_double(line, s.send_s);
  line += ',';
  append_int(line, s.counter_sent);
  line += ',';
  append_int(line, s.echoed_counter);
  line += '\n';
}

std::size_t power_of_two_at_least(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace

std::vector<std::string> timings_header() {
  return {"cycle",  "timestamp_s",  "gap_cycles",    "compute_s",
          "send_s", "counter_sent", "echoed_counter"};
}

TraceRecorder::TraceRecorder(const std::string& path, std::size_t capacity,
                             std::chrono::milliseconds drain_period,
                             const std::string& timings_path)
    : file_(path, trace_header()),
      timings_(timings_path.empty() ? nullptr
                                    : std::make_unique<CsvFile>(timings_path, timings_header())),
      slots_(power_of_two_at_least(std::max<std::size_t>(capacity, 2))),
      mask_(slots_.size() - 1),
      drain_period_(drain_period) {
  if (timings_) timings_block_.reserve(1 << 16);
  writer_ = std::thread([this] { write_loop(); });
}

TraceRecorder::~TraceRecorder() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  writer_.join();
}

bool TraceRecorder::push(const controller::ControllerInput& in,
                         const controller::ControllerOutput& out, const RobotStatus& robot,
                         const CycleStamp& stamp) {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  const std::size_t waiting = head - tail_.load(std::memory_order_acquire);
  if (waiting >= slots_.size()) return false;
  TraceRecord& slot = slots_[head & mask_];
  slot.input = in;
  slot.output = out;
  slot.robot = robot;
  slot.stamp = stamp;
  head_.store(head + 1, std::memory_order_release);
  if (waiting + 1 > high_water_.load(std::memory_order_relaxed))
    high_water_.store(waiting + 1, std::memory_order_relaxed);
  return true;
}

bool TraceRecorder::drain() {
  const std::size_t head = head_.load(std::memory_order_acquire);
  std::size_t tail = tail_.load(std::memory_order_relaxed);
  while (tail != head) {
    row_writer_.clear_block();
    timings_block_.clear();
    // Blocks of up to 256 rows: large writes, and the ring frees up as they go out.
    for (int n = 0; n < 256 && tail != head; ++n, ++tail) {
      const TraceRecord& r = slots_[tail & mask_];
      row_writer_.append_row({&r.input, &r.output, nullptr, &r.robot});
      if (timings_) append_timings_row(timings_block_, r.stamp);
    }
    try {
      file_.write_lines(row_writer_.block());
      if (timings_) timings_->write_lines(timings_block_);
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      failed_.store(true, std::memory_order_release);
      return false;
    }
    tail_.store(tail, std::memory_order_release);
  }
  return true;
}

void TraceRecorder::write_loop() {
  // The writer yields to the control loop when cores are short: nice 19 for this thread only
  // (Linux applies nice per thread). Failing to lower the priority only loses that preference.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait_for(lock, drain_period_, [this] { return stop_ || flush_requested_; });
    const bool stopping = stop_;
    lock.unlock();
    const bool ok = !failed_.load(std::memory_order_acquire) && drain();
    lock.lock();
    if (flush_requested_) {
      flush_requested_ = false;
      wake_.notify_all();
    }
    if (stopping || !ok) break;
  }
  flush_requested_ = false;
  wake_.notify_all();
}

void TraceRecorder::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (failed_.load(std::memory_order_acquire) || stop_) return;
  flush_requested_ = true;
  wake_.notify_all();
  wake_.wait(lock, [this] { return !flush_requested_; });
}

std::string TraceRecorder::error() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace wabench::trace
