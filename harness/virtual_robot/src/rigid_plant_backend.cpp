#include "harness/virtual_robot/rigid_plant_backend.hpp"

#include <algorithm>

namespace wabench::harness {
namespace {

// Moves `from` towards `to` by at most `max_step` in norm (the whole way if max_step <= 0).
Vec3 ramp(const Vec3& from, const Vec3& to, double max_step) {
  const Vec3 delta = to - from;
  const double norm = delta.norm();
  if (max_step <= 0.0 || norm <= max_step) {
    return to;
  }
  return from + delta * (max_step / norm);
}

}  // namespace

RigidPlantBackend::RigidPlantBackend(const RigidPlantParams& params) : plant_(params) {}

void RigidPlantBackend::step_cycle() {
  const double step = ramp_m_per_s2_ * kCyclePeriod_s;
  command_.twist_base.head<3>() =
      ramp(command_.twist_base.head<3>(), target_twist_.head<3>(), step);
  command_.twist_base.tail<3>() =
      ramp(command_.twist_base.tail<3>(), target_twist_.tail<3>(), step);
  plant_.apply(command_, kCyclePeriod_s);
  ++cycles_;
}

double RigidPlantBackend::timestamp_s() const {
  // A product, not a running sum, so the step stays 2 ms to rounding however long it runs.
  return static_cast<double>(cycles_) * kCyclePeriod_s;
}

RobotSnapshot RigidPlantBackend::snapshot() {
  const controller::ControllerInput& in = plant_.sense();
  RobotSnapshot s;
  s.actual_q_rad << 0.0, -1.57, 1.57, -1.57, -1.57, 0.0;
  s.target_q_rad = s.actual_q_rad;
  s.target_tcp_speed_base = command_.twist_base;
  // The rigid plant's sensor axes are the TCP's.
  fill_sensed_fields(in, controller::rotation_from_rotvec(in.tcp_pose_base.tail<3>()), s);
  return s;
}

void RigidPlantBackend::command_speedl(const Vec6& twist_base, double accel_m_per_s2) {
  target_twist_ = twist_base;
  ramp_m_per_s2_ = accel_m_per_s2;
}

void RigidPlantBackend::command_stop(double decel_m_per_s2) {
  target_twist_.setZero();
  ramp_m_per_s2_ = decel_m_per_s2;
}

void RigidPlantBackend::command_gripper(bool close, double /*force_N*/, double /*speed_m_per_s*/) {
  command_.gripper.close = close;
}

}  // namespace wabench::harness
