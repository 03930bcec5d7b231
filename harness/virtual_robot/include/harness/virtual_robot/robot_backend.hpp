#pragma once
/// What the virtual UR5e's RTDE server needs from a robot simulation: a plant stepped in
/// simulated 2 ms controller cycles that takes speedl / stop / gripper commands and reports what
/// a UR5e streams over RTDE.
///
/// Threading: the server calls a backend only from its cycle thread, one call at a time, so an
/// implementation needs no locking. Commands take effect in the next step_cycle() and hold until
/// replaced.

#include "controller/controller.hpp"

namespace wabench::harness {

using controller::Vec3;
using controller::Vec6;

/// Duration of one UR controller cycle [s]: the one control period.
inline constexpr double kCyclePeriod_s = controller::kControlPeriod_s;

/// The robot's state at the end of a cycle, in RTDE units and frames (README conventions).
struct RobotSnapshot {
  Vec6 actual_q_rad = Vec6::Zero();           ///< actual_q [rad]
  Vec6 actual_qd_rad_per_s = Vec6::Zero();    ///< actual_qd [rad/s]
  Vec6 target_q_rad = Vec6::Zero();           ///< target_q [rad]
  Vec6 target_qd_rad_per_s = Vec6::Zero();    ///< target_qd [rad/s]
  Vec6 actual_tcp_pose_base = Vec6::Zero();   ///< actual_TCP_pose: x y z [m], rotvec [rad]
  Vec6 actual_tcp_speed_base = Vec6::Zero();  ///< actual_TCP_speed: v [m/s], w [rad/s]
  Vec6 target_tcp_speed_base = Vec6::Zero();  ///< target_TCP_speed (the commanded twist)
  Vec6 actual_tcp_force_base = Vec6::Zero();  ///< actual_TCP_force [N, N m], base axes
  Vec6 ft_raw_wrench = Vec6::Zero();          ///< ft_raw_wrench [N, N m], sensor frame
  Vec3 tool_accelerometer_m_per_s2 = Vec3(0.0, 0.0, 9.81);  ///< specific force, sensor frame
  double gripper_width_m = 0.0;                             ///< finger opening [m]
  bool gripper_moving = false;                              ///< fingers in motion
  bool gripper_object_detected = false;                     ///< fingers stopped on an object
  double speed_scaling = 1.0;                               ///< speed_scaling (1 = no slowdown)
};

/// Fills the fields a UR5e reports from its sensors (TCP pose and speed, raw wrench and its base
/// form actual_TCP_force, accelerometer, gripper) from what the sensor model gave the controller;
/// R_base_sensor turns the raw wrench into base axes. speed_scaling is set to 1.
inline void fill_sensed_fields(const controller::ControllerInput& in,
                               const controller::Mat3& R_base_sensor, RobotSnapshot& s) {
  s.actual_tcp_pose_base = in.tcp_pose_base;
  s.actual_tcp_speed_base = in.tcp_speed_base;
  s.actual_tcp_force_base.head<3>() = R_base_sensor * in.ft_raw_wrench.head<3>();
  s.actual_tcp_force_base.tail<3>() = R_base_sensor * in.ft_raw_wrench.tail<3>();
  s.ft_raw_wrench = in.ft_raw_wrench;
  s.tool_accelerometer_m_per_s2 = in.tool_accelerometer_m_per_s2;
  s.gripper_width_m = in.gripper.width_m;
  s.gripper_moving = in.gripper.moving;
  s.gripper_object_detected = in.gripper.object_detected;
  s.speed_scaling = 1.0;
}

/// A robot simulation the server runs in real time; see the file comment for threading.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  /// Advances the simulation by one controller cycle (kCyclePeriod_s).
  virtual void step_cycle() = 0;
  /// Simulation time at the end of the last step [s]; 0 before the first.
  virtual double timestamp_s() const = 0;
  /// State at the end of the last step (non-const: sensing may draw noise).
  virtual RobotSnapshot snapshot() = 0;
  /// speedl: track `twist_base` (v [m/s], w [rad/s], base frame) ramping at `accel_m_per_s2`.
  virtual void command_speedl(const Vec6& twist_base, double accel_m_per_s2) = 0;
  /// stopl: decelerate the tool to rest at `decel_m_per_s2` and hold.
  virtual void command_stop(double decel_m_per_s2) = 0;
  /// Close (true) or open the gripper with a grip force [N] and finger speed [m/s].
  virtual void command_gripper(bool close, double force_N, double speed_m_per_s) = 0;

 protected:
  RobotBackend() = default;
  RobotBackend(const RobotBackend&) = default;
  RobotBackend& operator=(const RobotBackend&) = default;
};

}  // namespace wabench::harness
