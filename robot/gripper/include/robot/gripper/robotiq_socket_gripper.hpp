#pragma once
/// A Robotiq 2F gripper driven over the Robotiq URCap's ASCII server on the robot (port 63352,
/// robotiq_protocol.hpp), for a control loop that must never wait on the gripper.
///
/// Setup (constructor): connect, read STA and FLT; an inactive or faulted gripper is reset (ACT 0
/// until STA 0) and activated (ACT 1 until STA 3); GTO is read. After setup the gripper has not
/// moved unless it had to be activated (a 2F gripper strokes fully while activating).
///
/// Then a thread of its own polls at `poll_hz`: it sends the latest command if it differs from
/// the last one sent (`SET POS 255|0 SPE s FOR f GTO 1`; a new FOR or SPE while closed is the
/// same POS with GTO 1 again), reads PRE until it echoes the requested position, and reads OBJ,
/// POS, STA and FLT; the result is published for state().
/// Until PRE echoes the request the state says moving, so a stale OBJ 3 of the previous motion
/// is never read as "arrived". A lost connection or a reply that is late (`reply_timeout`) or
/// malformed ends the thread and is reported by state().connected = false (no reconnection);
/// a fault code is reported by state().fault. Neither stops anything: the caller decides.
///
/// Mappings (affine, register_from_value): FOR = 255 (force_N - min_force_N) / (max_force_N -
/// min_force_N), SPE likewise from the speed, both rounded and clamped to 0-255; width_m =
/// open_width_m + (closed_width_m - open_width_m) POS / 255. With the defaults (2F-140: 0.14 m
/// at POS 0, 0 at POS 255, 10-125 N, 0.03-0.25 m/s) this is also the range of the simulated
/// 2F-140 of the Bullet world (0.14 m open, 0 closed, 10-125 N). A real 2F-140 reaches its
/// mechanical limit short of POS 255, so its width is only approximately linear in POS.
///
/// Throws RobotiqSetupError from the constructor, naming host:port, the variable and what was
/// expected. command() and state() are real-time safe: lock-free (atomics, a seqlock), no
/// allocation, no system call but a vDSO clock read, never throw. They may be called from any
/// thread; the others (destructor, stop(), last_error()) not from the control loop.

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "robot/gripper/robotiq_protocol.hpp"

namespace wabench::gripper {

/// Setup of a RobotiqSocketGripper failed; the message names host:port and what failed.
class RobotiqSetupError : public std::runtime_error {
 public:
  /// Wraps the message.
  explicit RobotiqSetupError(const std::string& message) : std::runtime_error(message) {}
};

/// Where the server is and how the gripper maps to SI units.
struct RobotiqSocketOptions {
  std::string host;                   ///< the robot (the URCap server runs on it)
  std::uint16_t port = kRobotiqPort;  ///< the URCap server's port
  double poll_hz = 50.0;              ///< status polls per second (each: 4-5 round trips)
  std::chrono::milliseconds connect_timeout{2000};      ///< TCP connect
  std::chrono::milliseconds reply_timeout{500};         ///< one reply; later = connection lost
  std::chrono::milliseconds activation_timeout{10000};  ///< reset to STA 0, then to STA 3
  double open_width_m = 0.14;                           ///< width at POS 0 (2F-140)
  double closed_width_m = 0.0;                          ///< width at POS 255
  double min_force_N = k2F140MinForce_N;                ///< grip force at FOR 0 [N]
  double max_force_N = k2F140MaxForce_N;                ///< grip force at FOR 255 [N]
  double min_speed_m_per_s = k2F140MinSpeed_m_per_s;    ///< finger speed at SPE 0 [m/s]
  double max_speed_m_per_s = k2F140MaxSpeed_m_per_s;    ///< finger speed at SPE 255 [m/s]

  /// Throws std::invalid_argument naming the field, the value and what was expected.
  void validate() const;
};

/// The gripper's latest state, as published by the poll thread.
struct GripperFeedback {
  bool connected = false;           ///< the socket is up and the last poll was answered
  bool moving = false;              ///< a request not yet echoed by PRE, or GTO 1 and OBJ 0
  bool object_detected = false;     ///< GTO 1, request echoed, OBJ 1 or 2 (stopped on an object)
  double width_m = -1.0;            ///< opening from POS (linear map); -1 before the first poll
  int position = -1;                ///< POS 0 (open) - 255 (closed); -1 before the first poll
  int object_status = 0;            ///< OBJ
  int activation_status = 0;        ///< STA (3 = active)
  int fault = 0;                    ///< FLT, 0 = no fault (e.g. 14 = 0x0E overcurrent)
  double age_s = 0.0;               ///< time since the last complete poll [s]
  std::uint64_t polls = 0;          ///< complete polls so far (setup's included)
  std::uint64_t commands_sent = 0;  ///< SET go-to requests acknowledged
};

/// The client; see the file comment.
class RobotiqSocketGripper {
 public:
  /// Connects, activates if needed, polls once and starts the poll thread. Throws
  /// RobotiqSetupError (and std::invalid_argument for bad options).
  explicit RobotiqSocketGripper(RobotiqSocketOptions options);
  /// stop().
  ~RobotiqSocketGripper();
  RobotiqSocketGripper(const RobotiqSocketGripper&) = delete;
  RobotiqSocketGripper& operator=(const RobotiqSocketGripper&) = delete;

  /// Requests closing (POS 255) or opening (POS 0) with a grip force [N] and finger speed [m/s];
  /// sent by the poll thread at its next poll if its POS, FOR or SPE differ from the last command
  /// sent (so a new force while closed goes out as the close again). Real-time safe.
  void command(bool close, double force_N, double speed_m_per_s) noexcept;
  /// The latest published state; age_s is computed now. Real-time safe.
  GripperFeedback state() const noexcept;

  /// Ends the poll thread and closes the socket (the gripper keeps its last request); idempotent.
  void stop();
  /// Why the poll thread ended (empty while it runs or after stop()). Not real-time safe.
  std::string last_error() const;
  /// The options in use.
  const RobotiqSocketOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wabench::gripper
