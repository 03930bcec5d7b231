// The arm's speedl servo and the gripper's servo (servo.hpp).
#include "servo.hpp"

#include <algorithm>

#include "arm_membership.hpp"
#include "rigid_grasp.hpp"

namespace wabench::harness::detail {

void arm_servo_step(WorldState& m, const WorldParams& params, double dt_s) {
  ArmServo& s = m.servo;
  // speedl: ramp the commanded twist at the requested acceleration (linear and angular parts).
  Vector6d delta = s.twist_target_base - s.twist_cmd_base;
  const double max_step = s.accel_m_per_s2 * dt_s;
  for (Eigen::Index part = 0; part < 2; ++part) {
    auto seg = delta.segment<3>(3 * part);
    const double n = seg.norm();
    if (n > max_step) seg *= max_step / n;
  }
  s.twist_cmd_base += delta;

  // Joint speeds by damped least squares on the TCP Jacobian at the setpoint, then the joint
  // acceleration and speed limits, scaled uniformly so the direction of motion is kept.
  const robot::Matrix6d J =
      robot::geometric_jacobian(s.q_setpoint_rad, robot::gripper_flange_to_tcp());
  Vector6d qd = robot::damped_least_squares(J, s.twist_cmd_base, params.dls_damping);
  Vector6d dqd = qd - s.qd_setpoint_rad_per_s;
  const double accel_scale = dqd.cwiseAbs().maxCoeff() / (params.joint_accel_max_rad_s2 * dt_s);
  if (accel_scale > 1.0) dqd /= accel_scale;
  qd = s.qd_setpoint_rad_per_s + dqd;
  const double speed_scale = qd.cwiseAbs().maxCoeff() / params.joint_speed_max_rad_s;
  if (speed_scale > 1.0) qd /= speed_scale;

  btMultiBody& arm_mb = *m.bodies.arm.mb;
  if (params.arm_mode == ArmMode::kMultibody) {
    // The motors aim at the setpoint at the start of the step plus its speed over the step, so
    // the joint lands on the integrated setpoint at the end of it.
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      m.bodies.arm_motors[j]->setPositionTarget(s.q_setpoint_rad[i], params.servo_position_gain);
      m.bodies.arm_motors[j]->setVelocityTarget(qd[i], 1.0);
    }
  }
  s.q_setpoint_rad += qd * dt_s;
  s.qd_setpoint_rad_per_s = qd;
  if (params.arm_mode == ArmMode::kKinematic) {
    // Kinematic links are not integrated by Bullet: put them at the end of the step, moving at
    // the step's speed, so the dynamic bodies they carry see that speed in the solve.
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      arm_mb.setJointPos(m.links.arm_links[j], s.q_setpoint_rad[i]);
      arm_mb.setJointVel(m.links.arm_links[j], qd[i]);
    }
    m.bodies.arm.update();
    if (!m.bodies.arm_in_world) {
      arm_mb.updateCollisionObjectWorldTransforms(m.bodies.arm.world_to_local,
                                                  m.bodies.arm.local_origin);
    }
    if (m.bodies.split) place_split_gripper(m);
    update_arm_membership(m);
  }
}

void gripper_servo_step(WorldState& m, const WorldParams& params, double dt_s) {
  if (!m.links.has_gripper) return;
  GripperServo& g = m.gripper;
  // Gripper: the pad setpoint travels at the finger speed; when the pads are blocked the motors
  // saturate at the grip force.
  const double target = g.closing ? m.links.pad_upper_m : 0.0;
  const double step = std::clamp(target - g.pad_setpoint_m, -params.finger_speed_m_per_s * dt_s,
                                 params.finger_speed_m_per_s * dt_s);
  g.pad_setpoint_speed_m_per_s = step / dt_s;
  for (std::size_t p = 0; p < 2; ++p) {
    if (m.contact.stick.active) {  // blocked by the payload: the pads stay where they stopped
      m.bodies.pad_motors[p]->setPositionTarget(m.contact.stick.pad_hold_m[p], 1.0);
      m.bodies.pad_motors[p]->setVelocityTarget(0.0, 1.0);
    } else {
      m.bodies.pad_motors[p]->setPositionTarget(g.pad_setpoint_m, 1.0);
      m.bodies.pad_motors[p]->setVelocityTarget(g.pad_setpoint_speed_m_per_s, 1.0);
    }
  }
  g.pad_setpoint_m += step;
}

void place_split_gripper(WorldState& m) {
  const BodyState w3 = m.bodies.arm.body_state(m.links.wrist3_link);
  Eigen::Isometry3d T_w3 = Eigen::Isometry3d::Identity();
  T_w3.linear() = w3.R_world_com;
  T_w3.translation() = w3.com_m;
  const Eigen::Isometry3d T_g = T_w3 * m.links.T_w3com_gripcom;
  btMultiBody& g = *m.bodies.grip->mb;
  m.bodies.grip_base_pose = T_g;
  m.bodies.grip_base_omega = w3.omega_rad_per_s;
  m.bodies.grip_base_v = w3.v_m_per_s + w3.omega_rad_per_s.cross(T_g.translation() - w3.com_m);
  g.setBaseWorldTransform(to_bt(T_g));
  g.setBaseOmega(to_bt(m.bodies.grip_base_omega));
  g.setBaseVel(to_bt(m.bodies.grip_base_v));
  if (m.contact.stick.active) place_stuck_payload(m);
}

}  // namespace wabench::harness::detail
