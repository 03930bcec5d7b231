#pragma once
/// The Robotiq URCap's gripper server of the virtual UR5e: the URCap's ASCII protocol
/// (robot/gripper/robotiq_protocol.hpp) on 127.0.0.1, over the simulated gripper of a
/// RobotBackend.
///
/// It is a RobotBackend itself, wrapped around the simulation's: hand it to VirtualUr5eServer in
/// place of the simulation. The server's cycle thread stays the only caller of the simulation:
/// a go-to read from the socket waits in a mailbox and is applied at the start of the next
/// cycle (step_cycle()), and every snapshot() publishes the gripper state the GET replies
/// report, so PRE and OBJ always come from the same cycle.
///
/// Behaviour (per connection, one request per line):
/// - STA 0 until ACT 1, then 1 (activating) for `activation_cycles` cycles, then 3; ACT 0 resets
///   (STA 0). Both the reset and the start of an activation clear the fault code.
/// - SET stores POS, SPE, FOR, GTO, ATR, ARD (0-255) and answers `ack`. With GTO 1 and a SET of
///   POS, SPE, FOR or GTO, the request goes to the simulation: POS >= 128 closes, below opens
///   (the simulated fingers travel fully or stop on contact, intermediate positions are not
///   modelled), FOR 0-255 -> 0-125 N, SPE 0-255 -> 0-0.25 m/s. Before STA 3 nothing moves and
///   FLT becomes 5 (activation not completed) or, with ACT 0, 7 (activation bit not set).
///   GTO 0 does not stop the simulated fingers.
/// - PRE echoes the position request from the cycle after the SET; OBJ: 0 while GTO is 0 or the
///   fingers move, 2 stopped on an object while closing, 1 while opening, 3 at the request;
///   POS from the width: round(255 (open_width_m - width) / open_width_m), clamped to 0-255.
/// - A gripper command of the robot program (RobotBackend::command_gripper, e.g. the URCap
///   preamble's rq_close through the register protocol) counts as a request too.
/// - Anything else (unknown command or variable, SET of PRE/OBJ/STA/FLT, a value outside 0-255)
///   is answered `?` and a newline and changes nothing. What the real server answers is not
///   documented in the sources this was checked against.
///
/// Throws rtde::SocketError from the constructor when the port cannot be bound. The RobotBackend
/// functions follow RobotBackend's contract (one thread, the server's cycle thread); the other
/// public functions are thread-safe.

#include <cstdint>
#include <memory>

#include "harness/virtual_robot/robot_backend.hpp"

namespace wabench::harness {

/// Port and model of a RobotiqSocketServer.
struct RobotiqSocketServerOptions {
  std::uint16_t port = 0;           ///< port on 127.0.0.1; 0 = ephemeral (see port())
  int activation_cycles = 100;      ///< cycles STA stays 1 after ACT 1 (100 = 0.2 s)
  double open_width_m = 0.14;       ///< width at POS 0 (the simulated 2F-140's stroke)
  double max_force_N = 125.0;       ///< force at FOR 255
  double max_speed_m_per_s = 0.25;  ///< finger speed at SPE 255
};

/// The virtual URCap gripper server; see the file comment.
class RobotiqSocketServer final : public RobotBackend {
 public:
  /// Serves `simulation`'s gripper (which must outlive this object); binds the port and starts
  /// accepting at once.
  explicit RobotiqSocketServer(RobotBackend& simulation, RobotiqSocketServerOptions options = {});
  /// stop().
  ~RobotiqSocketServer() override;
  RobotiqSocketServer(const RobotiqSocketServer&) = delete;
  RobotiqSocketServer& operator=(const RobotiqSocketServer&) = delete;

  /// Applies a pending request, then steps the simulation.
  void step_cycle() override;
  double timestamp_s() const override;
  /// The simulation's snapshot; publishes its gripper state for GET.
  RobotSnapshot snapshot() override;
  void command_speedl(const Vec6& twist_base, double accel_m_per_s2) override;
  void command_stop(double decel_m_per_s2) override;
  /// Forwards to the simulation and records the request (POS 255 or 0, PRE, GTO 1).
  void command_gripper(bool close, double force_N, double speed_m_per_s) override;

  /// Port actually bound.
  std::uint16_t port() const;
  /// Connections currently open.
  int clients() const;
  /// Requests answered so far.
  long long requests() const;
  /// Reports fault `code` in FLT until the next ACT 0 (fault injection).
  void inject_fault(int code);
  /// Closes every connection (the clients see end of stream); new ones are accepted.
  void disconnect_clients();
  /// Closes the port and every connection and joins the threads; idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wabench::harness
