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
    const double late_ms = std::chrono::duration<double, std::milli>(now - deadline).count();
    if (late_ms > cycle_.max_late_ms) {
      cycle_.max_late_ms = late_ms;
      const std::lock_guard<std::mutex> lock(mutex_);
      stats_.max_late_ms = late_ms;
    }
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
  cycle_.snapshot = backend_.snapshot();
  const double t = backend_.timestamp_s();

  CycleRecord record;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    finish_cycle_locked(requests, change, t, start, record);
  }
  if (options_.on_cycle) {
    record.timestamp_s = t;
    record.inputs = &requests.in;
    record.snapshot = &cycle_.snapshot;
    record.protective_stop = requests.pstop;
    options_.on_cycle(record);
  }
}

void VirtualUr5eServer::Impl::take_requests_locked(server::CycleRequests& r) {
  r.in = inputs_.registers;  // inputs that arrived before this cycle take effect in it
  if (requests_.pending_program) {
    r.new_program = std::move(requests_.pending_program);
    requests_.pending_program.reset();
  }
  r.abort = std::exchange(requests_.abort_program, false);
  if (std::exchange(requests_.pstop_requested, false) && !faults_.pstop_active) {
    faults_.pstop_active = true;
    r.pstop_begins = true;
  }
  if (std::exchange(requests_.pstop_clear_requested, false) && faults_.pstop_active) {
    faults_.pstop_active = false;
    r.pstop_ends = true;
  }
  r.pstop = faults_.pstop_active;
}

// The robot-side program's life in this cycle: ended by an upload, started after its delay,
// paused by a protective stop, or stepped.
server::ProgramChange VirtualUr5eServer::Impl::advance_program(server::CycleRequests& r) {
  server::ProgramChange change;
  if (r.abort || r.new_program) {
    // An upload ends the running program first, as on a UR.
    cycle_.starting.reset();
    if (cycle_.program) {
      cycle_.program.reset();
      backend_.command_stop(cycle_.last_stop_decel_m_per_s2);
      change.status = ProgramStatus::kNone;
    }
  }
  if (r.new_program) {
    cycle_.starting = std::move(r.new_program);
    cycle_.start_countdown =
        std::chrono::duration_cast<std::chrono::microseconds>(options_.program_start_delay) /
        kPeriod;
  }
  if (cycle_.starting && cycle_.start_countdown-- <= 0) {
    cycle_.program.emplace(*cycle_.starting, options_.rest);
    cycle_.last_stop_decel_m_per_s2 = cycle_.starting->stop_decel_m_per_s2;
    cycle_.starting.reset();
    change.status = ProgramStatus::kRunning;
  }
  if (r.pstop) {
    // The program is paused; the arm brakes and holds.
    backend_.command_stop(options_.protective_stop_decel_m_per_s2);
  } else if (cycle_.program) {
    const ProgramEvent event =
        cycle_.program->step(r.in, cycle_.snapshot, backend_, cycle_.outputs);
    if (event != ProgramEvent::kRunning) {
      cycle_.program.reset();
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
  frame.snapshot = &cycle_.snapshot;
  frame.outputs = &cycle_.outputs;
  frame.inputs = &inputs_.registers.values;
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
    if (s.outputs.started && s.outputs.recipe) {
      if (s.outputs.countdown > 0) {
        --s.outputs.countdown;
      } else {
        s.outputs.countdown = s.outputs.period_cycles - 1;
        if (s.faults.drop_remaining > 0) {
          --s.faults.drop_remaining;
          ++stats_.packages_dropped;
        } else {
          for (std::size_t i = 0; i < s.outputs.fields.size(); ++i) {
            fill_value(s.outputs.fields[i], frame, s.outputs.values[i]);
          }
          if (s.faults.delay_remaining > 0 || !s.faults.delayed.empty()) {
            server::DelayedPackage d;
            d.release = now;
            if (s.faults.delay_remaining > 0) {
              --s.faults.delay_remaining;
              d.release += s.faults.delay;
            }
            s.outputs.recipe->encode(s.outputs.values, d.bytes);
            s.faults.delayed.push_back(std::move(d));
          } else if (s.send.out_sent < s.send.out.size()) {
            ++stats_.packages_skipped;  // the client is not reading: never queue or resend
          } else {
            s.outputs.recipe->encode(s.outputs.values, s.send.out);
            ++stats_.packages_sent;
          }
        }
      }
    }
    // Delayed packages leave in order once the first one is due.
    while (!s.faults.delayed.empty() && s.faults.delayed.front().release <= now) {
      const std::vector<std::uint8_t>& bytes = s.faults.delayed.front().bytes;
      s.send.out.insert(s.send.out.end(), bytes.begin(), bytes.end());
      s.faults.delayed.pop_front();
      ++stats_.packages_sent;
    }
    flush_locked(s, now);
  }
}

}  // namespace wabench::harness
