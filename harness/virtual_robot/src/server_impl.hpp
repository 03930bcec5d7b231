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

// A session's output stream: its recipe, the values it sends and its rate (locked).
struct SessionOutputs {
  std::optional<rtde::Recipe> recipe;
  std::vector<OutputField> fields;
  std::vector<rtde::Value> values;
  int period_cycles = 1;
  int countdown = 0;
  bool started = false;
};

// The non-blocking send path: bytes queued for the socket and how long it has refused them
// (locked).
struct SendQueue {
  std::vector<std::uint8_t> out;  // complete packages not yet written to the socket
  std::size_t out_sent = 0;
  bool blocked = false;
  Clock::time_point blocked_since;
};

// Packages dropped or held back by fault injection (locked).
struct SessionFaults {
  std::deque<DelayedPackage> delayed;
  int drop_remaining = 0;
  int delay_remaining = 0;
  Clock::duration delay{};
};

// The receiving side: input recipes, their decode buffer and the reply buffer (session thread
// only).
struct SessionReceive {
  std::vector<InputRecipe> input_recipes;
  std::vector<rtde::Value> input_values;
  std::vector<std::uint8_t> reply;
  int next_input_id = 1;
};

// One RTDE connection. Fields marked (locked) are guarded by Impl::mutex_; the rest belong to
// the session's own thread.
struct Session {
  int id = 0;
  rtde::TcpSocket socket;  // received on by the session thread; sent on under the lock
  std::thread thread;
  std::atomic<bool> done{false};

  SessionOutputs outputs;  // (locked)
  bool closing = false;    // (locked) shut down: nothing more is sent, inputs released
  SendQueue send;          // (locked)
  SessionFaults faults;    // (locked)
  SessionReceive receive;  // session thread only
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

// The bound port numbers (the options may ask for port 0).
struct Ports {
  std::uint16_t rtde = 0;
  std::uint16_t script = 0;
};

// The server's threads, joined by Impl::stop().
struct Threads {
  std::thread cycle;
  std::thread rtde;
  std::thread script;
};

// The input registers the clients write and which session owns each (locked).
struct ClientInputs {
  InputRegisters registers;
  std::map<std::string, int, std::less<>> owner;  // input name -> session id
};

// Injected faults in force (locked); pstop_active is set and cleared by the cycle.
struct InjectedFaults {
  std::set<std::string, std::less<>> not_found_outputs;
  std::set<std::string, std::less<>> in_use_inputs;
  bool pstop_active = false;
  bool refuse_start = false;
};

// What the other threads ask of the cycle, taken at its start (locked).
struct PendingRequests {
  bool pstop_requested = false;
  bool pstop_clear_requested = false;
  std::optional<WabenchProgram> pending_program;
  bool abort_program = false;
};

// The cycle thread's own state: the running program and what it reads and writes.
struct CycleState {
  std::optional<RegisterProgram> program;
  std::optional<WabenchProgram> starting;  // uploaded, waiting out program_start_delay
  long long start_countdown = 0;
  RegisterBank outputs;
  RobotSnapshot snapshot;
  double last_stop_decel_m_per_s2 = 0.0;
  double max_late_ms = 0.0;  // the latest a cycle ended past its slot (ServerStats' copy)
};

}  // namespace wabench::harness::server

namespace wabench::harness {

struct VirtualUr5eServer::Impl {
  using Clock = server::Clock;
  using Session = server::Session;

  Impl(RobotBackend& backend, VirtualUr5eOptions options);
  void stop();
  void log(const std::string& line) const;
  void close_session_locked(Session& s);  // rtde_session.cpp

  RobotBackend& backend_;
  const VirtualUr5eOptions options_;
  rtde::TcpListener rtde_listener_;
  rtde::TcpListener script_listener_;
  const server::Ports ports_;
  std::atomic<bool> stop_{false};
  server::Threads threads_;
  std::once_flag stopped_;

  mutable std::mutex mutex_;  // guards everything below up to the cycle-thread section
  mutable std::condition_variable cv_;
  std::vector<std::shared_ptr<Session>> sessions_;
  int next_session_id_ = 1;
  server::ClientInputs inputs_;
  server::InjectedFaults faults_;
  server::PendingRequests requests_;
  ServerStats stats_;

  // cycle thread only
  server::CycleState cycle_;

 private:
  // The threads' work, entered from the constructor.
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
  void close_hung_up_sessions_locked(const Session& except);

  // Script port (script_port.cpp).
  void script_loop();
  void handle_upload(const std::string& text);
};

}  // namespace wabench::harness
