#include "harness/virtual_robot/virtual_ur5e_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "harness/virtual_robot/rtde_fields.hpp"
#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/rtde/ur_status.hpp"
#include "robot/runner/realtime.hpp"

namespace wabench::harness {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using rtde::ByteSpan;
using rtde::FieldType;
using rtde::PackageType;

constexpr auto kPeriod = std::chrono::microseconds(2000);
constexpr auto kPoll = std::chrono::milliseconds(20);  // how often idle threads look at stop_
constexpr double kMaxFrequency_hz = 500.0;
constexpr std::size_t kMaxScriptBytes = 1 << 20;
constexpr std::size_t kMaxTextBytes = 255;
constexpr const char* kSource = "VirtualUR5e";

// UR status codes reported over RTDE.
constexpr std::int32_t kRobotModeRunning = rtde::code(rtde::RobotMode::kRunning);
constexpr std::int32_t kSafetyNormal = rtde::code(rtde::SafetyMode::kNormal);
constexpr std::int32_t kSafetyProtectiveStop = rtde::code(rtde::SafetyMode::kProtectiveStop);
constexpr std::uint32_t kRuntimeStopped = rtde::code(rtde::RuntimeState::kStopped);
constexpr std::uint32_t kRuntimePlaying = rtde::code(rtde::RuntimeState::kPlaying);
constexpr std::uint32_t kRuntimePaused = rtde::code(rtde::RuntimeState::kPaused);
constexpr std::int32_t kJointRunning = 253;

std::array<double, 6> to_array(const Vec6& v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::array<double, 3> to_array(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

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

// Binds one of the server's ports; the error names the port (its role and address) rather than
// the socket layer, so a busy script port does not read as an RTDE failure.
rtde::TcpListener bind_port(const char* role, std::uint16_t port) {
  try {
    return rtde::TcpListener::bind_loopback(port);
  } catch (const rtde::SocketError& e) {
    const std::string where = std::string(role) + " 127.0.0.1:" + std::to_string(port);
    if (e.error_number() != 0) {
      throw std::system_error(e.error_number(), std::generic_category(), where);
    }
    throw std::runtime_error(where + ": " + e.what());
  }
}

// True once the peer has closed or reset the connection as far as the kernel knows now, whether
// or not the session thread has read the end of stream yet. A client's close reaches us before
// anything it sends on a later connection.
bool peer_hung_up(const rtde::TcpSocket& socket) {
  if (!socket.is_open()) {
    return true;
  }
  pollfd p{socket.fd(), POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR | POLLNVAL)) != 0;
}

std::string truncated(std::string s) {
  if (s.size() > kMaxTextBytes) {
    s.resize(kMaxTextBytes);
  }
  return s;
}

// Everything an output field can report in one cycle.
struct Frame {
  double timestamp_s = 0.0;
  const RobotSnapshot* snapshot = nullptr;
  const RegisterBank* outputs = nullptr;
  const RegisterBank* inputs = nullptr;
  std::int32_t safety_mode = kSafetyNormal;
  std::uint32_t runtime_state = kRuntimeStopped;
  std::uint32_t robot_status_bits = 0;
  std::uint32_t safety_status_bits = 0;
  double execution_time_s = 0.0;
};

// Writes the field's current value into `v` (already of the field's type: no allocation).
void fill_value(const OutputField& f, const Frame& fr, rtde::Value& v) {
  const RobotSnapshot& s = *fr.snapshot;
  const auto i = static_cast<std::size_t>(f.index);
  switch (f.source) {
    case OutputSource::kZero:
      break;
    case OutputSource::kTimestamp:
      v = fr.timestamp_s;
      break;
    case OutputSource::kActualQ:
      v = to_array(s.actual_q_rad);
      break;
    case OutputSource::kActualQd:
      v = to_array(s.actual_qd_rad_per_s);
      break;
    case OutputSource::kTargetQ:
      v = to_array(s.target_q_rad);
      break;
    case OutputSource::kTargetQd:
      v = to_array(s.target_qd_rad_per_s);
      break;
    case OutputSource::kActualTcpPose:
    case OutputSource::kTargetTcpPose:
      v = to_array(s.actual_tcp_pose_base);
      break;
    case OutputSource::kActualTcpSpeed:
      v = to_array(s.actual_tcp_speed_base);
      break;
    case OutputSource::kTargetTcpSpeed:
      v = to_array(s.target_tcp_speed_base);
      break;
    case OutputSource::kActualTcpForce:
      v = to_array(s.actual_tcp_force_base);
      break;
    case OutputSource::kFtRawWrench:
      v = to_array(s.ft_raw_wrench);
      break;
    case OutputSource::kToolAccelerometer:
      v = to_array(s.tool_accelerometer_m_per_s2);
      break;
    case OutputSource::kRobotMode:
      v = kRobotModeRunning;
      break;
    case OutputSource::kJointMode:
      v = std::array<std::int32_t, 6>{kJointRunning, kJointRunning, kJointRunning,
                                      kJointRunning, kJointRunning, kJointRunning};
      break;
    case OutputSource::kSafetyMode:
    case OutputSource::kSafetyStatus:
      v = fr.safety_mode;
      break;
    case OutputSource::kRuntimeState:
      v = fr.runtime_state;
      break;
    case OutputSource::kRobotStatusBits:
      v = fr.robot_status_bits;
      break;
    case OutputSource::kSafetyStatusBits:
      v = fr.safety_status_bits;
      break;
    case OutputSource::kSpeedScaling:
      v = s.speed_scaling;
      break;
    case OutputSource::kTargetSpeedFraction:
      v = 1.0;
      break;
    case OutputSource::kActualExecutionTime:
      v = fr.execution_time_s * 1e3;  // UR reports milliseconds
      break;
    case OutputSource::kOutputIntRegister:
      v = fr.outputs->int_registers[i];
      break;
    case OutputSource::kOutputDoubleRegister:
      v = fr.outputs->double_registers[i];
      break;
    case OutputSource::kOutputBitWord:
      v = pack_bit_word(fr.outputs->bits, f.index);
      break;
    case OutputSource::kOutputBitRegister:
      v = fr.outputs->bits[i];
      break;
    case OutputSource::kInputIntRegister:
      v = fr.inputs->int_registers[i];
      break;
    case OutputSource::kInputDoubleRegister:
      v = fr.inputs->double_registers[i];
      break;
    case OutputSource::kInputBitWord:
      v = pack_bit_word(fr.inputs->bits, f.index);
      break;
    case OutputSource::kInputBitRegister:
      v = fr.inputs->bits[i];
      break;
  }
}

struct InputRecipe {
  rtde::Recipe recipe;
  std::vector<InputField> fields;
};

struct DelayedPackage {
  Clock::time_point release;
  std::vector<std::uint8_t> bytes;
};

// One RTDE connection. Fields marked (locked) are guarded by Impl::mutex_; the rest belong to
// the session's own thread.
struct Session {
  int id = 0;
  rtde::TcpSocket socket;  // received on by the session thread; sent on under the lock
  std::thread thread;
  std::atomic<bool> done{false};

  // (locked)
  std::optional<rtde::Recipe> output_recipe;
  std::vector<OutputField> output_fields;
  std::vector<rtde::Value> output_values;
  int period_cycles = 1;
  int countdown = 0;
  bool started = false;
  bool closing = false;           // shut down: nothing more is sent, inputs released
  std::vector<std::uint8_t> out;  // complete packages not yet written to the socket
  std::size_t out_sent = 0;
  bool blocked = false;
  Clock::time_point blocked_since;
  std::deque<DelayedPackage> delayed;
  int drop_remaining = 0;
  int delay_remaining = 0;
  Clock::duration delay{};

  // session thread only
  std::vector<InputRecipe> input_recipes;
  std::vector<rtde::Value> input_values;
  std::vector<std::uint8_t> reply;
  int next_input_id = 1;
};

}  // namespace

struct VirtualUr5eServer::Impl {
  Impl(RobotBackend& backend, VirtualUr5eOptions options);
  void stop();

  void cycle_loop();
  void run_cycle();
  void publish_locked(const Frame& frame, Clock::time_point now);
  void flush_locked(Session& s, Clock::time_point now);
  void send_locked(Session& s, const std::vector<std::uint8_t>& bytes);
  void broadcast_text_locked(const std::string& message, rtde::MessageLevel level);
  void close_session_locked(Session& s);
  void close_hung_up_sessions_locked(const Session& except);

  void rtde_accept_loop();
  void reap_sessions(bool all);
  void session_loop(Session& s);
  void handle_package(Session& s, ByteSpan package);
  void setup_outputs(Session& s, ByteSpan package);
  void setup_inputs(Session& s, ByteSpan package);
  void apply_inputs(Session& s, ByteSpan package);

  void script_loop();
  void handle_upload(const std::string& text);

  void log(const std::string& line) const;

  RobotBackend& backend_;
  const VirtualUr5eOptions options_;
  rtde::TcpListener rtde_listener_;
  rtde::TcpListener script_listener_;
  const std::uint16_t rtde_port_;
  const std::uint16_t script_port_;
  std::atomic<bool> stop_{false};
  std::thread cycle_thread_;
  std::thread rtde_thread_;
  std::thread script_thread_;
  std::once_flag stopped_;

  mutable std::mutex mutex_;  // guards everything below up to the cycle-thread section
  mutable std::condition_variable cv_;
  std::vector<std::shared_ptr<Session>> sessions_;
  int next_session_id_ = 1;
  InputRegisters inputs_;
  std::map<std::string, int, std::less<>> input_owner_;  // input name -> session id
  std::set<std::string, std::less<>> not_found_outputs_;
  std::set<std::string, std::less<>> in_use_inputs_;
  bool pstop_requested_ = false;
  bool pstop_clear_requested_ = false;
  bool pstop_active_ = false;
  bool refuse_start_ = false;
  std::optional<WabenchProgram> pending_program_;
  bool abort_program_ = false;
  ServerStats stats_;

  // cycle thread only
  std::optional<RegisterProgram> program_;
  std::optional<WabenchProgram> starting_;  // uploaded, waiting out program_start_delay
  long long start_countdown_ = 0;
  RegisterBank outputs_;
  RobotSnapshot snapshot_;
  double last_stop_decel_m_per_s2_ = 0.0;
};

VirtualUr5eServer::Impl::Impl(RobotBackend& backend, VirtualUr5eOptions options)
    : backend_(backend),
      options_(std::move(options)),
      rtde_listener_(bind_port("RTDE port", options_.rtde_port)),
      script_listener_(bind_port("script port", options_.script_port)),
      rtde_port_(rtde_listener_.port()),
      script_port_(script_listener_.port()) {
  snapshot_ = backend_.snapshot();
  cycle_thread_ = std::thread([this] { cycle_loop(); });
  rtde_thread_ = std::thread([this] { rtde_accept_loop(); });
  script_thread_ = std::thread([this] { script_loop(); });
}

void VirtualUr5eServer::Impl::stop() {
  std::call_once(stopped_, [this] {
    stop_ = true;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& s : sessions_) {
        close_session_locked(*s);  // the shutdown wakes the session thread's poll at once
      }
    }
    cycle_thread_.join();
    script_thread_.join();
    rtde_thread_.join();  // joins the session threads on its way out
    cv_.notify_all();
  });
}

void VirtualUr5eServer::Impl::log(const std::string& line) const {
  if (options_.log) {
    options_.log(line);
  } else {
    std::cerr << "[virtual UR5e] " << line << '\n';
  }
}

// ---------------------------------------------------------------------------------------------
// Cycle thread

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
  InputRegisters in;
  std::optional<WabenchProgram> new_program;
  bool abort = false;
  bool pstop_begins = false;
  bool pstop_ends = false;
  bool pstop = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    in = inputs_;  // inputs that arrived before this cycle take effect in it
    if (pending_program_) {
      new_program = std::move(pending_program_);
      pending_program_.reset();
    }
    abort = std::exchange(abort_program_, false);
    if (std::exchange(pstop_requested_, false) && !pstop_active_) {
      pstop_active_ = true;
      pstop_begins = true;
    }
    if (std::exchange(pstop_clear_requested_, false) && pstop_active_) {
      pstop_active_ = false;
      pstop_ends = true;
    }
    pstop = pstop_active_;
  }

  std::optional<ProgramStatus> status;
  std::string text;
  if (abort || new_program) {
    // An upload ends the running program first, as on a UR.
    starting_.reset();
    if (program_) {
      program_.reset();
      backend_.command_stop(last_stop_decel_m_per_s2_);
      status = ProgramStatus::kNone;
    }
  }
  if (new_program) {
    starting_ = std::move(new_program);
    start_countdown_ =
        std::chrono::duration_cast<std::chrono::microseconds>(options_.program_start_delay) /
        kPeriod;
  }
  if (starting_ && start_countdown_-- <= 0) {
    program_.emplace(*starting_, options_.rest);
    last_stop_decel_m_per_s2_ = starting_->stop_decel_m_per_s2;
    starting_.reset();
    status = ProgramStatus::kRunning;
  }
  if (pstop) {
    // The program is paused; the arm brakes and holds.
    backend_.command_stop(options_.protective_stop_decel_m_per_s2);
  } else if (program_) {
    const ProgramEvent event = program_->step(in, snapshot_, backend_, outputs_);
    if (event != ProgramEvent::kRunning) {
      program_.reset();
      if (event == ProgramEvent::kEnded) {
        status = ProgramStatus::kEnded;
      } else {
        status = event == ProgramEvent::kWatchdogStopped ? ProgramStatus::kWatchdogStopped
                                                         : ProgramStatus::kWatchdogPaused;
        text = "RTDE watchdog: input not updated in time; program " +
               std::string(event == ProgramEvent::kWatchdogStopped ? "stopped" : "paused");
      }
    }
  }
  backend_.step_cycle();
  snapshot_ = backend_.snapshot();
  const double t = backend_.timestamp_s();

  CycleRecord record;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (status) {
      stats_.program = *status;
    }
    if (!text.empty()) {
      broadcast_text_locked(text, rtde::MessageLevel::kWarning);
      log(text);
    }
    if (pstop_begins) {
      stats_.protective_stop = true;
      log("protective stop (injected)");
    }
    if (pstop_ends) {
      stats_.protective_stop = false;
      log("protective stop cleared");
    }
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
    ++stats_.cycles;
    publish_locked(frame, Clock::now());
    record.cycle = stats_.cycles;
    record.program = stats_.program;
    cv_.notify_all();
  }
  if (options_.on_cycle) {
    record.timestamp_s = t;
    record.inputs = &in;
    record.snapshot = &snapshot_;
    record.protective_stop = pstop;
    options_.on_cycle(record);
  }
}

void VirtualUr5eServer::Impl::publish_locked(const Frame& frame, Clock::time_point now) {
  for (const auto& sp : sessions_) {
    Session& s = *sp;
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
            DelayedPackage d;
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

void VirtualUr5eServer::Impl::flush_locked(Session& s, Clock::time_point now) {
  while (!s.closing && s.out_sent < s.out.size()) {
    // Never block under the lock: a full socket keeps its bytes for the next cycle.
    const ssize_t n = ::send(s.socket.fd(), s.out.data() + s.out_sent, s.out.size() - s.out_sent,
                             MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      s.out_sent += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      break;
    } else {
      // The peer is gone; the session thread sees it on its next receive.
      close_session_locked(s);
    }
  }
  if (s.out_sent >= s.out.size()) {
    s.out.clear();  // keeps its capacity
    s.out_sent = 0;
    s.blocked = false;
    return;
  }
  if (!s.blocked) {
    s.blocked = true;
    s.blocked_since = now;
  } else if (now - s.blocked_since > options_.slow_client_timeout && !s.closing) {
    log("client " + s.socket.peer() + " stopped reading; disconnecting it");
    close_session_locked(s);
  }
}

void VirtualUr5eServer::Impl::send_locked(Session& s, const std::vector<std::uint8_t>& bytes) {
  if (s.closing) {
    return;
  }
  s.out.insert(s.out.end(), bytes.begin(), bytes.end());
  flush_locked(s, Clock::now());
}

void VirtualUr5eServer::Impl::broadcast_text_locked(const std::string& message,
                                                    rtde::MessageLevel level) {
  std::vector<std::uint8_t> bytes;
  rtde::TextMessage{truncated(message), kSource, level}.encode(bytes);
  for (const auto& s : sessions_) {
    send_locked(*s, bytes);
  }
}

// Every way a session ends goes through here, under the lock: its inputs are released and its
// stream stops before the socket is shut down, so a client that sees the close and connects
// again finds its registers free. The session thread wakes on the shutdown and finishes.
void VirtualUr5eServer::Impl::close_session_locked(Session& s) {
  for (auto it = input_owner_.begin(); it != input_owner_.end();) {
    it = it->second == s.id ? input_owner_.erase(it) : std::next(it);
  }
  if (s.started) {
    s.started = false;
    --stats_.streaming_clients;
  }
  s.closing = true;
  s.socket.shutdown();
}

// Closes the sessions whose client has closed its end but whose thread has not yet read it (it
// may not have run since): their registers must not stay claimed by a connection that is gone.
void VirtualUr5eServer::Impl::close_hung_up_sessions_locked(const Session& except) {
  for (const auto& other : sessions_) {
    if (other.get() != &except && !other->closing && peer_hung_up(other->socket)) {
      close_session_locked(*other);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// RTDE connections

void VirtualUr5eServer::Impl::rtde_accept_loop() {
  while (!stop_) {
    std::optional<rtde::TcpSocket> accepted;
    try {
      accepted = rtde_listener_.accept(kPoll);
    } catch (const rtde::SocketError& e) {
      log(std::string("RTDE accept failed: ") + e.what());
    }
    reap_sessions(false);
    if (!accepted) {
      continue;
    }
    auto session = std::make_shared<Session>();
    session->socket = std::move(*accepted);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      session->id = next_session_id_++;
      sessions_.push_back(session);
      stats_.rtde_clients = static_cast<int>(sessions_.size());
      if (stop_) {
        close_session_locked(*session);
      }
    }
    Session* raw = session.get();
    session->thread = std::thread([this, raw] { session_loop(*raw); });
    cv_.notify_all();
  }
  reap_sessions(true);
}

void VirtualUr5eServer::Impl::reap_sessions(bool all) {
  std::vector<std::shared_ptr<Session>> finished;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      if (all || (*it)->done) {
        finished.push_back(*it);
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
    stats_.rtde_clients = static_cast<int>(sessions_.size());
  }
  for (const auto& s : finished) {
    if (s->thread.joinable()) {
      s->thread.join();
    }
  }
}

void VirtualUr5eServer::Impl::session_loop(Session& s) {
  // Inputs take effect in the cycle they arrive: their thread must not wait for a time slice.
  runner::set_realtime_priority(options_.realtime_priority);
  rtde::Framer framer;
  std::array<std::uint8_t, 16384> buf{};
  try {
    while (!stop_) {
      const std::size_t n = s.socket.receive(buf.data(), buf.size(), kPoll);
      if (n == 0) {
        continue;
      }
      framer.feed(ByteSpan{buf.data(), n});
      while (const std::optional<ByteSpan> package = framer.next()) {
        handle_package(s, *package);
      }
    }
  } catch (const rtde::SocketError&) {
    // Closed by the client, by disconnect_clients() or by stop(): a normal end.
  } catch (const std::exception& e) {
    log("dropping RTDE client " + s.socket.peer() + ": " + e.what());
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    close_session_locked(s);
    s.socket.close();
  }
  s.done = true;
  cv_.notify_all();
}

void VirtualUr5eServer::Impl::handle_package(Session& s, ByteSpan package) {
  s.reply.clear();
  switch (rtde::package_type(package)) {
    case PackageType::kRequestProtocolVersion: {
      const auto request = rtde::ProtocolVersionRequest::decode(package);
      rtde::ProtocolVersionReply{request.version == rtde::kProtocolVersion}.encode(s.reply);
      break;
    }
    case PackageType::kGetUrcontrolVersion:
      rtde::UrcontrolVersionRequest::decode(package);
      options_.version.encode(s.reply);
      break;
    case PackageType::kTextMessage: {
      const auto message = rtde::TextMessage::decode(package);
      log("client " + s.socket.peer() + " says (" + rtde::level_name(message.level) + ", " +
          message.source + "): " + message.message);
      return;
    }
    case PackageType::kControlPackageSetupOutputs:
      setup_outputs(s, package);
      return;
    case PackageType::kControlPackageSetupInputs:
      setup_inputs(s, package);
      return;
    case PackageType::kControlPackageStart: {
      rtde::StartRequest::decode(package);
      const std::lock_guard<std::mutex> lock(mutex_);
      const bool ok = s.output_recipe.has_value() && !refuse_start_;
      if (ok && !s.started && !s.closing) {
        s.started = true;
        s.countdown = 0;
        ++stats_.streaming_clients;
      }
      rtde::StartReply{ok}.encode(s.reply);
      send_locked(s, s.reply);
      cv_.notify_all();
      return;
    }
    case PackageType::kControlPackagePause: {
      rtde::PauseRequest::decode(package);
      const std::lock_guard<std::mutex> lock(mutex_);
      if (s.started) {
        s.started = false;
        --stats_.streaming_clients;
      }
      rtde::PauseReply{true}.encode(s.reply);
      send_locked(s, s.reply);
      cv_.notify_all();
      return;
    }
    case PackageType::kDataPackage:
      apply_inputs(s, package);
      return;
    default:
      throw rtde::ProtocolError("unknown package type " +
                                std::to_string(static_cast<unsigned>(rtde::package_type(package))));
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  send_locked(s, s.reply);
}

void VirtualUr5eServer::Impl::setup_outputs(Session& s, ByteSpan package) {
  const auto request = rtde::SetupOutputsRequest::decode(package);
  rtde::SetupOutputsReply reply;
  reply.recipe_id = 1;
  std::vector<OutputField> fields;
  std::vector<rtde::RecipeField> recipe_fields;
  const bool rate_ok = std::isfinite(request.frequency_hz) && request.frequency_hz > 0.0 &&
                       request.frequency_hz <= kMaxFrequency_hz;
  const std::lock_guard<std::mutex> lock(mutex_);
  bool usable = rate_ok && !request.names.empty();
  for (const std::string& name : request.names) {
    std::optional<OutputField> f =
        find_output_field(name, {options_.version.major, options_.version.minor});
    if (!rate_ok || not_found_outputs_.count(name) != 0) {
      f.reset();
    }
    if (!f) {
      reply.types.push_back(FieldType::kNotFound);
      usable = false;
      continue;
    }
    reply.types.push_back(f->type);
    fields.push_back(*f);
    recipe_fields.push_back({name, f->type});
  }
  if (!rate_ok) {
    // Recipe id 0 and every field NOT_FOUND: the client cannot use it; the text says why.
    reply.recipe_id = 0;
    rtde::TextMessage{truncated("output frequency " + std::to_string(request.frequency_hz) +
                                " Hz refused: must be in (0, 500]"),
                      kSource, rtde::MessageLevel::kError}
        .encode(s.reply);
  }
  reply.encode(s.reply);
  if (usable) {
    s.output_recipe.emplace(reply.recipe_id, std::move(recipe_fields));
    s.output_fields = std::move(fields);
    s.output_values = s.output_recipe->default_values();
    s.period_cycles =
        std::max(1, static_cast<int>(std::lround(kMaxFrequency_hz / request.frequency_hz)));
    s.countdown = 0;
  } else {
    // An unusable recipe cannot be started; a running stream stops.
    s.output_recipe.reset();
    if (s.started) {
      s.started = false;
      --stats_.streaming_clients;
    }
  }
  send_locked(s, s.reply);
}

void VirtualUr5eServer::Impl::setup_inputs(Session& s, ByteSpan package) {
  const auto request = rtde::SetupInputsRequest::decode(package);
  rtde::SetupInputsReply reply;
  std::vector<InputField> fields;
  std::vector<rtde::RecipeField> recipe_fields;
  const std::lock_guard<std::mutex> lock(mutex_);
  close_hung_up_sessions_locked(s);
  // A closing session claims nothing: its registers were released when it was closed.
  bool usable = !request.names.empty() && s.next_input_id <= 255 && !s.closing;
  for (const std::string& name : request.names) {
    const std::optional<InputField> f = find_input_field(name);
    if (!f) {
      reply.types.push_back(FieldType::kNotFound);
      usable = false;
      continue;
    }
    const auto owner = input_owner_.find(name);
    const bool in_use = in_use_inputs_.count(name) != 0 ||
                        (options_.fieldbus_owns_low_registers && is_fieldbus_input(*f)) ||
                        (owner != input_owner_.end() && owner->second != s.id);
    if (in_use) {
      reply.types.push_back(FieldType::kInUse);
      usable = false;
      continue;
    }
    reply.types.push_back(f->type);
    fields.push_back(*f);
    recipe_fields.push_back({name, f->type});
  }
  if (usable) {
    reply.recipe_id = static_cast<std::uint8_t>(s.next_input_id++);
    for (const rtde::RecipeField& f : recipe_fields) {
      input_owner_[f.name] = s.id;
    }
    s.input_recipes.push_back(
        {rtde::Recipe(reply.recipe_id, std::move(recipe_fields)), std::move(fields)});
  } else {
    reply.recipe_id = 0;
  }
  reply.encode(s.reply);
  send_locked(s, s.reply);
}

void VirtualUr5eServer::Impl::apply_inputs(Session& s, ByteSpan package) {
  const rtde::DataPackageView view = rtde::DataPackageView::decode(package);
  for (const InputRecipe& r : s.input_recipes) {
    if (r.recipe.id() != view.recipe_id) {
      continue;
    }
    r.recipe.decode(package, s.input_values);  // outside the lock: session-owned buffers
    const std::lock_guard<std::mutex> lock(mutex_);
    if (s.closing) {
      return;  // released: the registers may belong to another client by now
    }
    for (std::size_t i = 0; i < r.fields.size(); ++i) {
      apply_input(r.fields[i], s.input_values[i], inputs_);
    }
    ++stats_.inputs_received;
    return;
  }
  const std::string text =
      "DATA_PACKAGE for unknown input recipe " + std::to_string(view.recipe_id) + " ignored";
  log("client " + s.socket.peer() + ": " + text);
  std::vector<std::uint8_t> bytes;
  rtde::TextMessage{text, kSource, rtde::MessageLevel::kWarning}.encode(bytes);
  const std::lock_guard<std::mutex> lock(mutex_);
  send_locked(s, bytes);
}

// ---------------------------------------------------------------------------------------------
// Script port

void VirtualUr5eServer::Impl::script_loop() {
  std::array<std::uint8_t, 4096> buf{};
  while (!stop_) {
    std::optional<rtde::TcpSocket> conn;
    try {
      conn = script_listener_.accept(kPoll);
    } catch (const rtde::SocketError& e) {
      log(std::string("script accept failed: ") + e.what());
    }
    if (!conn) {
      continue;
    }
    ScriptAssembler assembler;
    std::size_t received = 0;
    try {
      while (!stop_) {
        const std::size_t n = conn->receive(buf.data(), buf.size(), kPoll);
        if (n == 0) {
          continue;
        }
        received += n;
        if (received > kMaxScriptBytes) {
          log("script connection " + conn->peer() + " sent more than 1 MiB; closing it");
          break;
        }
        // Bytes as text: URScript is ASCII.
        assembler.feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n));
        while (std::optional<std::string> program = assembler.next_program()) {
          handle_upload(*program);
        }
      }
    } catch (const rtde::SocketError&) {
      // The sender closed the connection: what is left is the last program.
    }
    const std::string rest = assembler.take_rest();
    if (!stop_ && rest.find_first_not_of(" \t\r\n") != std::string::npos) {
      handle_upload(rest);
    }
  }
}

void VirtualUr5eServer::Impl::handle_upload(const std::string& text) {
  ProgramParse parse = parse_wabench_program(text);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (parse.program) {
    pending_program_ = std::move(parse.program);
    abort_program_ = false;
    ++stats_.programs_started;
    log("program wabench_speedl accepted");
  } else {
    pending_program_.reset();
    abort_program_ = true;
    ++stats_.programs_refused;
    stats_.last_refusal = parse.error;
    const std::string message = "script refused: " + parse.error;
    broadcast_text_locked(message, rtde::MessageLevel::kError);
    log(message);
  }
  cv_.notify_all();
}

// ---------------------------------------------------------------------------------------------
// Public interface

VirtualUr5eServer::VirtualUr5eServer(RobotBackend& backend, VirtualUr5eOptions options)
    : impl_(std::make_unique<Impl>(backend, std::move(options))) {}

VirtualUr5eServer::~VirtualUr5eServer() {
  stop();
}

void VirtualUr5eServer::stop() {
  impl_->stop();
}

std::uint16_t VirtualUr5eServer::rtde_port() const {
  return impl_->rtde_port_;
}

std::uint16_t VirtualUr5eServer::script_port() const {
  return impl_->script_port_;
}

ServerStats VirtualUr5eServer::stats() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  return impl_->stats_;
}

bool VirtualUr5eServer::wait_until(const std::function<bool(const ServerStats&)>& predicate,
                                   std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mutex_);
  return impl_->cv_.wait_for(lock, timeout, [&] { return predicate(impl_->stats_); });
}

void VirtualUr5eServer::drop_next_packages(int count) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    s->drop_remaining += std::max(count, 0);
  }
}

void VirtualUr5eServer::delay_next_packages(std::chrono::milliseconds delay, int count) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    s->delay_remaining = std::max(count, 0);
    s->delay = std::max(delay, std::chrono::milliseconds{0});
  }
}

void VirtualUr5eServer::disconnect_clients() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    impl_->close_session_locked(*s);
  }
  impl_->log("disconnecting every RTDE client (injected)");
}

void VirtualUr5eServer::protective_stop() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->pstop_requested_ = true;
  impl_->pstop_clear_requested_ = false;
}

void VirtualUr5eServer::clear_protective_stop() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->pstop_requested_ = false;
  impl_->pstop_clear_requested_ = true;
}

void VirtualUr5eServer::set_output_not_found(const std::string& name, bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  if (enabled) {
    impl_->not_found_outputs_.insert(name);
  } else {
    impl_->not_found_outputs_.erase(name);
  }
}

void VirtualUr5eServer::set_input_in_use(const std::string& name, bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  if (enabled) {
    impl_->in_use_inputs_.insert(name);
  } else {
    impl_->in_use_inputs_.erase(name);
  }
}

void VirtualUr5eServer::set_refuse_start(bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->refuse_start_ = enabled;
}

void VirtualUr5eServer::clear_faults() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->refuse_start_ = false;
  for (const auto& s : impl_->sessions_) {
    s->drop_remaining = 0;
    s->delay_remaining = 0;
  }
  impl_->not_found_outputs_.clear();
  impl_->in_use_inputs_.clear();
  impl_->pstop_requested_ = false;
  impl_->pstop_clear_requested_ = true;
}

}  // namespace wabench::harness
