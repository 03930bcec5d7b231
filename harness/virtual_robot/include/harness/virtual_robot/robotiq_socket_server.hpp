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
///   modelled), FOR 0-255 -> 10-125 N, SPE 0-255 -> 0.03-0.25 m/s (affine, as the 2F-140's:
///   gripper::value_from_register). A SET of a new FOR while closed (same POS, GTO 1) gives the
///   simulated gripper the new force on the object. Before STA 3 nothing moves and FLT becomes 5
///   (activation not completed) or, with ACT 0, 7 (activation bit not set). GTO 0 does not stop
///   the simulated fingers.
/// - PRE echoes the position request from the cycle after the SET; OBJ: 0 while GTO is 0 or the
///   fingers move, 2 stopped on an object while closing, 1 while opening, 3 at the request;
///   POS from the width: round(255 (open_width_m - width) / open_width_m), clamped to 0-255.
/// - A gripper command of the robot program (RobotBackend::command_gripper, e.g. the URCap
///   preamble's rq_close through the register protocol) counts as a request too, its force and
///   speed turned into FOR and SPE by the inverse map (gripper::register_from_value).
/// - last_go_to() tells the latest request that reached the simulation, from either source.
/// - Anything else (unknown command or variable, SET of PRE/OBJ/STA/FLT, a value outside 0-255)
///   is answered `?` and a newline and changes nothing. What the real server answers is not
///   documented in the sources this was checked against.
///
/// Throws rtde::SocketError from the constructor when the port cannot be bound. The RobotBackend
/// functions follow RobotBackend's contract (one thread, the server's cycle thread); the other
/// public functions are thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "harness/virtual_robot/robot_backend.hpp"
#include "robot/gripper/robotiq_protocol.hpp"

namespace wabench::harness {

/// Port and model of a RobotiqSocketServer.
struct RobotiqSocketServerOptions {
  std::uint16_t port = 0;       ///< port on 127.0.0.1; 0 = ephemeral (see port())
  int activation_cycles = 100;  ///< cycles STA stays 1 after ACT 1 (100 = 0.2 s)
  double open_width_m = 0.14;   ///< width at POS 0 (the simulated 2F-140's stroke)
  double min_force_N = gripper::k2F140MinForce_N;              ///< force at FOR 0 [N]
  double max_force_N = gripper::k2F140MaxForce_N;              ///< force at FOR 255 [N]
  double min_speed_m_per_s = gripper::k2F140MinSpeed_m_per_s;  ///< finger speed at SPE 0 [m/s]
  double max_speed_m_per_s = gripper::k2F140MaxSpeed_m_per_s;  ///< finger speed at SPE 255 [m/s]
};

/// A go-to request as the simulation received it.
struct RobotiqGoTo {
  int position = 0;          ///< POS requested (255 closed, 0 open)
  int speed = 0;             ///< SPE
  int force = 0;             ///< FOR
  double force_N = 0.0;      ///< the force handed to the simulation [N]
  bool from_socket = false;  ///< a client's SET (else the robot program's gripper command)
  std::array<gripper::SetPair, gripper::kMaxSetPairs> set{};  ///< from_socket: that SET's pairs
  std::size_t set_count = 0;                                  ///< ... how many
  long long count = 0;  ///< requests so far, this one included (0: none yet)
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
  /// The latest go-to request that reached the simulation (count 0 before the first).
  RobotiqGoTo last_go_to() const;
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
