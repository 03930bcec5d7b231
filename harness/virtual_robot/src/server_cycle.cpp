// The virtual UR5e's stepping thread: one cycle every 2 ms on absolute deadlines, in which the
// robot program reads the inputs and commands the backend, the backend steps, and every started
// client gets its output package.
#include <time.h>

#include <cerrno>
#include <utility>

#include "robot/runner/realtime.hpp"
#include "server_impl.hpp"

namespace wabench::harness {
namespace {

using server::Clock;
using server::kPeriod;

// UR status codes reported over RTDE.
constexpr std::int32_t kSafetyNormal = rtde::code(rtde::SafetyMode::kNormal);
constexpr std::int32_t kSafetyProtectiveStop = rtde::code(rtde::SafetyMode::kProtectiveStop);
constexpr std::uint32_t kRuntimeStopped = rtde::code(rtde::RuntimeState::kStopped);
constexpr std::uint32_t kRuntimePlaying = rtde::code(rtde::RuntimeState::kPlaying);
constexpr std::uint32_t kRuntimePaused = rtde::code(rtde::RuntimeState::kPaused);

void sleep_until(Clock::time_point deadline) {
  // steady_clock is CLOCK_MONOTONIC on Linux; an absolute deadline cannot accumulate drift.
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

void VirtualUr5eServer::Impl::cycle_loop() {
  if (const std::string why = runner::set_realtime_priority(options_.realtime_priority);
      !why.empty())
    log(why + "; the cycle runs with normal scheduling");
  Clock::time_point deadline = Clock::now();
  while (!stop_) {
    run_cycle();
    deadline += kPeriod;
    const Clock::time_point now = Clock::now();
    if (now - deadline > kPeriod / 2) {
      // Missed the slot: skip to the next one in phase instead of running cycles back to back,
      // which would leave clients no time to answer and read as stale counters.
      const auto missed = (now - deadline) / kPeriod + 1;
      deadline += missed * kPeriod;
      const std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.overruns;
      stats_.skipped_periods += static_cast<long long>(missed);
    }
    sleep_until(deadline);
  }
}

void VirtualUr5eServer::Impl::run_cycle() {
  const Clock::time_point start = Clock::now();
  server::CycleRequests requests;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    take_requests_locked(requests);
  }
  const server::ProgramChange change = advance_program(requests);
  backend_.step_cycle();
  snapshot_ = backend_.snapshot();
  const double t = backend_.timestamp_s();

  CycleRecord record;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    finish_cycle_locked(requests, change, t, start, record);
  }
  if (options_.on_cycle) {
    record.timestamp_s = t;
    record.inputs = &requests.in;
    record.snapshot = &snapshot_;
    record.protective_stop = requests.pstop;
    options_.on_cycle(record);
  }
}

void VirtualUr5eServer::Impl::take_requests_locked(server::CycleRequests& r) {
  r.in = inputs_;  // inputs that arrived before this cycle take effect in it
  if (pending_program_) {
    r.new_program = std::move(pending_program_);
    pending_program_.reset();
  }
  r.abort = std::exchange(abort_program_, false);
  if (std::exchange(pstop_requested_, false) && !pstop_active_) {
    pstop_active_ = true;
    r.pstop_begins = true;
  }
  if (std::exchange(pstop_clear_requested_, false) && pstop_active_) {
    pstop_active_ = false;
    r.pstop_ends = true;
  }
  r.pstop = pstop_active_;
}

// The robot-side program's life in this cycle: ended by an upload, started after its delay,
// paused by a protective stop, or stepped.
server::ProgramChange VirtualUr5eServer::Impl::advance_program(server::CycleRequests& r) {
  server::ProgramChange change;
  if (r.abort || r.new_program) {
    // An upload ends the running program first, as on a UR.
    starting_.reset();
    if (program_) {
      program_.reset();
      backend_.command_stop(last_stop_decel_m_per_s2_);
      change.status = ProgramStatus::kNone;
    }
  }
  if (r.new_program) {
    starting_ = std::move(r.new_program);
    start_countdown_ =
        std::chrono::duration_cast<std::chrono::microseconds>(options_.program_start_delay) /
        kPeriod;
  }
  if (starting_ && start_countdown_-- <= 0) {
    program_.emplace(*starting_, options_.rest);
    last_stop_decel_m_per_s2_ = starting_->stop_decel_m_per_s2;
    starting_.reset();
    change.status = ProgramStatus::kRunning;
  }
  if (r.pstop) {
    // The program is paused; the arm brakes and holds.
    backend_.command_stop(options_.protective_stop_decel_m_per_s2);
  } else if (program_) {
    const ProgramEvent event = program_->step(r.in, snapshot_, backend_, outputs_);
    if (event != ProgramEvent::kRunning) {
      program_.reset();
      if (event == ProgramEvent::kEnded) {
        change.status = ProgramStatus::kEnded;
      } else {
        change.status = event == ProgramEvent::kWatchdogStopped ? ProgramStatus::kWatchdogStopped
                                                                : ProgramStatus::kWatchdogPaused;
        change.text = "RTDE watchdog: input not updated in time; program " +
                      std::string(event == ProgramEvent::kWatchdogStopped ? "stopped" : "paused");
      }
    }
  }
  return change;
}

// The cycle's end under the lock: status and log lines, the output packages, the waiters.
void VirtualUr5eServer::Impl::finish_cycle_locked(const server::CycleRequests& r,
                                                  const server::ProgramChange& change, double t,
                                                  Clock::time_point start, CycleRecord& record) {
  if (change.status) {
    stats_.program = *change.status;
  }
  if (!change.text.empty()) {
    broadcast_text_locked(change.text, rtde::MessageLevel::kWarning);
    log(change.text);
  }
  if (r.pstop_begins) {
    stats_.protective_stop = true;
    log("protective stop (injected)");
  }
  if (r.pstop_ends) {
    stats_.protective_stop = false;
    log("protective stop cleared");
  }
  const Frame frame = frame_locked(t, r.pstop, start);
  ++stats_.cycles;
  publish_locked(frame, Clock::now());
  record.cycle = stats_.cycles;
  record.program = stats_.program;
  cv_.notify_all();
}

Frame VirtualUr5eServer::Impl::frame_locked(double t, bool pstop, Clock::time_point start) const {
  Frame frame;
  frame.timestamp_s = t;
  frame.snapshot = &snapshot_;
  frame.outputs = &outputs_;
  frame.inputs = &inputs_.values;
  const bool running = stats_.program == ProgramStatus::kRunning;
  frame.safety_mode = pstop ? kSafetyProtectiveStop : kSafetyNormal;
  if (running) {
    frame.runtime_state = pstop ? kRuntimePaused : kRuntimePlaying;
  } else {
    frame.runtime_state =
        stats_.program == ProgramStatus::kWatchdogPaused ? kRuntimePaused : kRuntimeStopped;
  }
  // Bit 0 power on, bit 1 program running; safety bit 0 normal, 2 protective stop, 10 stopped
  // due to safety.
  frame.robot_status_bits = 1U | (running && !pstop ? 2U : 0U);
  frame.safety_status_bits = pstop ? (1U << 2) | (1U << 10) : 1U;
  frame.execution_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return frame;
}

void VirtualUr5eServer::Impl::publish_locked(const Frame& frame, Clock::time_point now) {
  for (const auto& sp : sessions_) {
    server::Session& s = *sp;
    if (s.closing) {
      continue;
    }
    if (s.started && s.output_recipe) {
      if (s.countdown > 0) {
        --s.countdown;
      } else {
        s.countdown = s.period_cycles - 1;
        if (s.drop_remaining > 0) {
          --s.drop_remaining;
          ++stats_.packages_dropped;
        } else {
          for (std::size_t i = 0; i < s.output_fields.size(); ++i) {
            fill_value(s.output_fields[i], frame, s.output_values[i]);
          }
          if (s.delay_remaining > 0 || !s.delayed.empty()) {
            server::DelayedPackage d;
            d.release = now;
            if (s.delay_remaining > 0) {
              --s.delay_remaining;
              d.release += s.delay;
            }
            s.output_recipe->encode(s.output_values, d.bytes);
            s.delayed.push_back(std::move(d));
          } else if (s.out_sent < s.out.size()) {
            ++stats_.packages_skipped;  // the client is not reading: never queue or resend
          } else {
            s.output_recipe->encode(s.output_values, s.out);
            ++stats_.packages_sent;
          }
        }
      }
    }
    // Delayed packages leave in order once the first one is due.
    while (!s.delayed.empty() && s.delayed.front().release <= now) {
      const std::vector<std::uint8_t>& bytes = s.delayed.front().bytes;
      s.out.insert(s.out.end(), bytes.begin(), bytes.end());
      s.delayed.pop_front();
      ++stats_.packages_sent;
    }
    flush_locked(s, now);
  }
}

}  // namespace wabench::harness
