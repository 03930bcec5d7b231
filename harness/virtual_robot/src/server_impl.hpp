#pragma once
/// The virtual UR5e server's state and its threads' work, one unit per job (private to the
/// virtual_robot library):
/// - server_cycle.cpp: the stepping thread (2 ms deadlines, the program, the backend, the
///   output packages);
/// - rtde_session.cpp: the RTDE connections (accept, one thread per client, the protocol's
///   requests, the non-blocking send path, closing);
/// - script_port.cpp: the script port (uploads recognised or refused);
/// - virtual_ur5e_server.cpp: construction, stop, and the public interface (stats, fault
///   injection).
/// One mutex (Impl::mutex_) guards the state the threads share; see the members' comments.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "harness/virtual_robot/rtde_fields.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "output_values.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/rtde/socket.hpp"

namespace wabench::harness::server {

using Clock = std::chrono::steady_clock;

// The robot's cycle (kCyclePeriod_s, whole microseconds) and its rate, the highest an output
// recipe may ask for.
inline constexpr auto kPeriod =
    std::chrono::round<std::chrono::microseconds>(std::chrono::duration<double>(kCyclePeriod_s));
inline constexpr auto kPoll =
    std::chrono::milliseconds(20);  // how often idle threads look at stop_
inline constexpr double kMaxFrequency_hz = 1.0 / kCyclePeriod_s;
inline constexpr const char* kSource = "VirtualUR5e";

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

// What the cycle takes from the other threads at its start, under the lock.
struct CycleRequests {
  InputRegisters in;  // inputs that arrived before this cycle take effect in it
  std::optional<WabenchProgram> new_program;
  bool abort = false;
  bool pstop_begins = false;
  bool pstop_ends = false;
  bool pstop = false;
};

// What the cycle's program step changed, reported under the lock at its end.
struct ProgramChange {
  std::optional<ProgramStatus> status;
  std::string text;  // a warning for every client and the log; empty: none
};

}  // namespace wabench::harness::server

namespace wabench::harness {

struct VirtualUr5eServer::Impl {
  using Clock = server::Clock;
  using Session = server::Session;

  Impl(RobotBackend& backend, VirtualUr5eOptions options);
  void stop();
  void log(const std::string& line) const;

  // Cycle thread (server_cycle.cpp).
  void cycle_loop();
  void run_cycle();
  void take_requests_locked(server::CycleRequests& requests);
  server::ProgramChange advance_program(server::CycleRequests& requests);
  void finish_cycle_locked(const server::CycleRequests& requests,
                           const server::ProgramChange& change, double t, Clock::time_point start,
                           CycleRecord& record);
  Frame frame_locked(double t, bool pstop, Clock::time_point start) const;
  void publish_locked(const Frame& frame, Clock::time_point now);

  // RTDE connections (rtde_session.cpp).
  void rtde_accept_loop();
  void reap_sessions(bool all);
  void session_loop(Session& s);
  void handle_package(Session& s, rtde::ByteSpan package);
  void setup_outputs(Session& s, rtde::ByteSpan package);
  void setup_inputs(Session& s, rtde::ByteSpan package);
  void apply_inputs(Session& s, rtde::ByteSpan package);
  void flush_locked(Session& s, Clock::time_point now);
  void send_locked(Session& s, const std::vector<std::uint8_t>& bytes);
  void broadcast_text_locked(const std::string& message, rtde::MessageLevel level);
  void close_session_locked(Session& s);
  void close_hung_up_sessions_locked(const Session& except);

  // Script port (script_port.cpp).
  void script_loop();
  void handle_upload(const std::string& text);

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

}  // namespace wabench::harness
