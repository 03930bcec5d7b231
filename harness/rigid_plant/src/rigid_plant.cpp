#include "harness/rigid_plant/rigid_plant.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::harness {

using controller::rotation_from_rotvec;
using controller::rotvec_from_rotation;

RigidPlantParams noisy_plant_for(controller::ControllerParams& params) {
  RigidPlantParams plant;
  plant.force_noise_std_N = 0.1;
  plant.torque_noise_std_Nm = 0.005;
  plant.start_tcp_base_m = params.task.waypoints.start_m;
  params.tool.mass_kg = plant.tool_mass_kg;
  return plant;
}

RigidPlant::RigidPlant(const RigidPlantParams& params)
    : params_(params),
      p_(params.start_tcp_base_m),
      R_(rotation_from_rotvec(params.tcp_rotvec_rad)),
      width_m_(params.open_width_m),
      com_m_(params.payload_com_from_tcp_base_m),
      rng_(params.seed) {}

const controller::ControllerInput& RigidPlant::sense() {
  const Vec3 s_base = a_ - params_.gravity_base_m_per_s2;  // specific force
  // Flange and sensor (at the flange) from the TCP pose.
  const Vec3 p_sensor = p_ - R_ * params_.tcp_offset_m;
  Vec3 f_base = -params_.tool_mass_kg * s_base;
  Vec3 tau_sensor_base = (R_ * params_.tool_com_sensor_m).cross(f_base);
  if (attached_) {
    const Vec3 f_payload = -params_.payload_mass_kg * s_base;
    const Vec3 lever = p_ + com_m_ - p_sensor;
    f_base += f_payload;
    tau_sensor_base += lever.cross(f_payload);
    const bool over_support =
        (p_.head<2>() - params_.support.xy_m).cwiseAbs().maxCoeff() < params_.support.half_size_m;
    if (over_support && p_.z() < params_.support.tcp_z_m) {
      const Vec3 f_support(0.0, 0.0,
                           params_.support.stiffness_N_per_m * (params_.support.tcp_z_m - p_.z()));
      f_base += f_support;
      tau_sensor_base += lever.cross(f_support);
    }
  }
  Vec6 wrench;
  wrench.head<3>() = R_.transpose() * f_base;
  wrench.tail<3>() = R_.transpose() * tau_sensor_base;
  wrench += params_.wrench_bias + params_.wrench_drift_per_s * time_s_;
  for (int i = 0; i < 3; ++i) {
    wrench[i] += params_.force_noise_std_N * normal_(rng_);
    wrench[i + 3] += params_.torque_noise_std_Nm * normal_(rng_);
  }
  Vec3 accel = R_.transpose() * s_base;
  for (int i = 0; i < 3; ++i) accel[i] += params_.accel_noise_std_m_per_s2 * normal_(rng_);

  input_.timestamp_s = time_s_;
  input_.tcp_pose_base.head<3>() = p_;
  input_.tcp_pose_base.tail<3>() = rotvec_from_rotation(R_);
  input_.tcp_speed_base.head<3>() = v_;
  input_.tcp_speed_base.tail<3>() = w_;
  input_.ft_raw_wrench = wrench;
  input_.tool_accelerometer_m_per_s2 = accel;
  input_.gripper.width_m = width_m_;
  const double target = closing_ ? params_.object_width_m : params_.open_width_m;
  input_.gripper.moving = std::abs(width_m_ - target) > 1e-6;
  input_.gripper.object_detected = closing_ && !input_.gripper.moving;
  return input_;
}

void RigidPlant::apply(const controller::ControllerOutput& cmd, double dt) {
  const double alpha = 1.0 - std::exp(-dt / params_.servo_time_constant_s);
  const Vec3 v_next = v_ + alpha * (cmd.twist_base.head<3>() - v_);
  a_ = (v_next - v_) / dt;
  p_ += 0.5 * (v_ + v_next) * dt;
  v_ = v_next;
  w_ += alpha * (cmd.twist_base.tail<3>() - w_);
  R_ = rotation_from_rotvec(w_ * dt) * R_;

  closing_ = cmd.gripper.close;
  const double target = closing_ ? params_.object_width_m : params_.open_width_m;
  const double step = params_.finger_speed_m_per_s * dt;
  width_m_ += std::clamp(target - width_m_, -step, step);
  if (closing_ && !dropped_ && std::abs(width_m_ - params_.object_width_m) < 1e-6) attached_ = true;
  if (!closing_ && width_m_ > params_.object_width_m + 0.005) attached_ = false;
  grasped_s_ = attached_ ? grasped_s_ + dt : 0.0;
  const double turn_s = grasped_s_ - params_.grasp.turn_start_s;
  if (attached_ && turn_s > 0.0 && turn_s <= params_.grasp.turn_duration_s) {
    // About up x r_h by a positive angle: the CoM sinks, |r| kept.
    const Vec3 up = -params_.gravity_base_m_per_s2.normalized();
    const Vec3 axis = up.cross(com_m_ - com_m_.dot(up) * up);
    if (axis.norm() > 0.0) {
      const double angle = params_.grasp.turn_rate_deg_per_s * M_PI / 180.0 * dt;
      com_m_ = Eigen::AngleAxisd(angle, axis.normalized()) * com_m_;
    }
  }
  if (attached_ && grasped_s_ > params_.grasp.drop_after_s) {
    attached_ = false;
    dropped_ = true;
  }
  time_s_ += dt;
}

}  // namespace wabench::harness
