#pragma once
/// The virtual UR5e: an RTDE (protocol v2) server and a script port in front of a RobotBackend,
/// run in real time at 500 Hz, so the hardware runner can be exercised without a robot.
///
/// - RTDE on 127.0.0.1 (`rtde_port`): version negotiation (only 2 accepted), controller version,
///   text messages both ways, output setup with UR's type strings (NOT_FOUND for unknown names,
///   frequencies outside (0, 500] refused), input setup (NOT_FOUND, IN_USE for registers another
///   connected client owns and, with `fieldbus_owns_low_registers`, for registers 0-23), START
///   (refused without a usable output recipe), PAUSE, and input data packages applied in the
///   cycle they arrive and kept. Each started client gets one output package per cycle (fewer at
///   a lower setup frequency); a package that cannot be written at once because the client is
///   not reading is skipped, never queued or resent; a client that stays unread for
///   `slow_client_timeout` is dropped, as the controller does. Client sockets are drained
///   continuously by a thread per client. A closed connection's input registers are free at
///   once: released before the server closes a socket, and a client's own close is seen at the
///   next input setup, so a client that reconnects at once can claim them again.
/// - Script port (`script_port`, like the secondary interface 30002): program text is read until
///   the connection closes or a `def ... end` block is followed by its call. The runner's
///   wabench_speedl program is recognised (parse_wabench_program) and its register protocol
///   executed every cycle (RegisterProgram) from `program_start_delay` after the upload;
///   anything else is refused with a TEXT_MESSAGE to every RTDE client and a log line. An upload
///   ends the running program first, as on a UR.
/// - Cycle thread: absolute 2 ms deadlines (clock_nanosleep on CLOCK_MONOTONIC), so the rate does
///   not drift. A cycle that overruns its slot by more than half a period skips to the next slot
///   in phase (counted in ServerStats) rather than bursting, so clients always get a cycle to
///   answer in; simulated time then lags wall time. Simulated time advances exactly one cycle per
///   output package.
/// - Fault injection (thread-safe): dropped packages, delayed packages, disconnects, protective
///   stop, NOT_FOUND outputs, IN_USE inputs, a refused START.
///
/// Status fields: robot_mode 7 (running); safety_mode 1 (normal) or 3 (protective stop);
/// runtime_state 1 (stopped), 2 (playing) or 4 (paused: protective stop, watchdog "pause").
///
/// Throws std::system_error from the constructor when a port cannot be bound, naming the port
/// ("script port 127.0.0.1:30002: Address already in use"). Every public member function is
/// thread-safe. The backend must outlive the server and is used only from the cycle thread.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "harness/virtual_robot/robot_backend.hpp"
#include "harness/virtual_robot/script_program.hpp"
#include "robot/rtde/packages/urcontrol_version.hpp"

namespace wabench::harness {

/// State of the robot-side program.
enum class ProgramStatus : std::uint8_t {
  kNone,             ///< nothing uploaded (or the last upload was refused)
  kRunning,          ///< wabench_speedl executing
  kEnded,            ///< ended on mode 2
  kWatchdogStopped,  ///< stopped by rtde_set_watchdog
  kWatchdogPaused,   ///< paused by rtde_set_watchdog
};

/// What one controller cycle did, as handed to VirtualUr5eOptions::on_cycle.
struct CycleRecord {
  long long cycle = 0;                      ///< cycles run so far, this one included
  double timestamp_s = 0.0;                 ///< timestamp of this cycle's output package
  const InputRegisters* inputs = nullptr;   ///< the input registers the program read this cycle
  const RobotSnapshot* snapshot = nullptr;  ///< the robot at the end of the cycle
  ProgramStatus program = ProgramStatus::kNone;  ///< robot-side program after the cycle
  bool protective_stop = false;                  ///< safety_mode 3 in this cycle
};

/// Called from the cycle thread at the end of every cycle, after the output packages went out
/// and without the server's lock: it may call the server's fault injection (which then acts
/// from the next cycle on), and must return quickly. The pointers live for the call only.
using CycleObserver = std::function<void(const CycleRecord&)>;

/// Receives the server's log lines (refused programs, watchdog, dropped clients, faults). Called
/// from the server's threads, possibly with its lock held: it must not call the server.
using ServerLog = std::function<void(const std::string&)>;

/// Ports, behaviour and limits of a VirtualUr5eServer.
struct VirtualUr5eOptions {
  std::uint16_t rtde_port = 0;    ///< RTDE port on 127.0.0.1; 0 = ephemeral (see rtde_port())
  std::uint16_t script_port = 0;  ///< script port on 127.0.0.1; 0 = ephemeral
  /// A fieldbus adapter owns input registers 0-23 (and bit registers 0-63): IN_USE to RTDE.
  bool fieldbus_owns_low_registers = false;
  /// Reported by GET_URCONTROL_VERSION.
  rtde::UrcontrolVersionReply version{5, 15, 0, 0};
  /// Deceleration of a protective stop [m/s^2] (UR stops within a few tens of ms).
  double protective_stop_decel_m_per_s2 = 20.0;
  /// Time from a recognised upload to the program's first statement (a controller compiles
  /// and starts a script; the runner starts streaming inputs meanwhile, before the watchdog is
  /// armed).
  std::chrono::milliseconds program_start_delay{100};
  /// When stopl() considers the tool at rest.
  RestThresholds rest;
  /// A client whose socket stayed full this long is disconnected.
  std::chrono::milliseconds slow_client_timeout{2000};
  /// Log sink; empty writes to stderr.
  ServerLog log;
  /// Per-cycle observer (tests, `wabench serve`'s fault schedule); empty: none.
  CycleObserver on_cycle;
  /// SCHED_FIFO priority (1-99) of the cycle thread and the client threads, which apply the
  /// inputs; 0 keeps normal scheduling. Refused by the system: logged, and the server runs on.
  int realtime_priority = 0;
};

/// Counters and state for tests and `wabench serve`'s status line.
struct ServerStats {
  long long cycles = 0;            ///< controller cycles run
  long long overruns = 0;          ///< cycles that ended more than half a period late
  long long skipped_periods = 0;   ///< 2 ms slots skipped after overruns (simulated time lags)
  double max_late_ms = 0.0;        ///< the latest a cycle ended past its slot [ms]
  long long packages_sent = 0;     ///< output data packages handed to sockets
  long long packages_dropped = 0;  ///< dropped by fault injection
  long long packages_skipped = 0;  ///< skipped because a client was not reading
  long long inputs_received = 0;   ///< input data packages applied
  int rtde_clients = 0;            ///< connected RTDE clients
  int streaming_clients = 0;       ///< of which started
  int programs_started = 0;        ///< recognised uploads
  int programs_refused = 0;        ///< refused uploads
  ProgramStatus program = ProgramStatus::kNone;  ///< robot-side program
  bool protective_stop = false;                  ///< safety_mode 3
  std::string last_refusal;                      ///< why the last upload was refused
};

/// The virtual UR5e; see the file comment.
class VirtualUr5eServer {
 public:
  /// Binds both ports and starts the threads; the backend starts being stepped at once.
  explicit VirtualUr5eServer(RobotBackend& backend, VirtualUr5eOptions options = {});
  /// stop().
  ~VirtualUr5eServer();
  VirtualUr5eServer(const VirtualUr5eServer&) = delete;
  VirtualUr5eServer& operator=(const VirtualUr5eServer&) = delete;

  /// Stops the cycle, disconnects every client and joins the threads; idempotent.
  void stop();

  /// RTDE port actually bound.
  std::uint16_t rtde_port() const;
  /// Script port actually bound.
  std::uint16_t script_port() const;

  /// A copy of the counters.
  ServerStats stats() const;
  /// Waits until `predicate(stats)` holds (checked every cycle and on client events); false on
  /// timeout.
  bool wait_until(const std::function<bool(const ServerStats&)>& predicate,
                  std::chrono::milliseconds timeout) const;

  /// Each connected client loses its next `count` output packages (timestamp gaps).
  void drop_next_packages(int count);
  /// Each connected client's next `count` output packages leave `delay` late; packages behind
  /// them wait too (TCP keeps order), so count 1 is a stall followed by a burst.
  void delay_next_packages(std::chrono::milliseconds delay, int count = 1);
  /// Closes every RTDE connection (the clients' next receive throws once drained).
  void disconnect_clients();
  /// Protective stop: safety_mode 3, the program paused, the backend stopped at once at
  /// protective_stop_decel_m_per_s2.
  void protective_stop();
  /// Unlocks a protective stop: safety_mode 1, a paused program resumes.
  void clear_protective_stop();
  /// Answers NOT_FOUND for output `name` in later setups (or stops doing so).
  void set_output_not_found(const std::string& name, bool enabled = true);
  /// Answers IN_USE for input `name` in later setups (or stops doing so).
  void set_input_in_use(const std::string& name, bool enabled = true);
  /// Refuses CONTROL_PACKAGE_START from now on even with a usable output recipe (or stops
  /// doing so), as a controller that is not ready would.
  void set_refuse_start(bool enabled = true);
  /// Cancels pending drops and delays, named-field faults, a refused START and a protective
  /// stop.
  void clear_faults();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wabench::harness
