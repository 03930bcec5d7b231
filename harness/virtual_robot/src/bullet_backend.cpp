#include "harness/virtual_robot/bullet_backend.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wabench::harness {
namespace {

// The virtual UR5e is the robot: its world steps the 2 ms servo cycle, one per server cycle,
// whatever period the client's controller runs at (RTDE decimates the output stream for it).
// The world validates its parameters when it is built.
TrialConfig at_servo_cycle(TrialConfig config) {
  config.scene.control_period_s = kCyclePeriod_s;
  return config;
}

}  // namespace

BulletBackend::BulletBackend(const TrialConfig& config)
    : sim_(at_servo_cycle(config)), layers_(config.controller.placement.layers) {
  update_snapshot();
}

void BulletBackend::update_snapshot() {
  sim_.sense(in_);
  const World& w = sim_.world();
  RobotSnapshot& s = snapshot_;
  s.actual_q_rad = in_.q_rad;
  s.actual_qd_rad_per_s = in_.qd_rad_per_s;
  s.target_q_rad = w.q_setpoint_rad();
  s.target_qd_rad_per_s = in_.qd_rad_per_s;
  s.target_tcp_speed_base = target_twist_;
  // Raw wrench in base axes: R_base_sensor from the world's flange pose.
  fill_sensed_fields(in_, w.sensor_pose_base().rotation(), s);
}

void BulletBackend::step_cycle() {
  World& w = sim_.world();
  w.step_control();
  ++cycles_;
  if (release_pending_ && w.truth().held_payload() != block_) {
    // The pads let go of the released block: the next layer's block waits at the pick point.
    release_pending_ = false;
    ++releases_;
    if (releases_ < layers_) block_ = sim_.add_layer_object(releases_);
  }
  update_snapshot();
}

double BulletBackend::timestamp_s() const {
  // A product, not the world's running sum, so the RTDE timestamp steps by 2 ms to rounding.
  return static_cast<double>(cycles_) * kCyclePeriod_s;
}

RobotSnapshot BulletBackend::snapshot() {
  return snapshot_;
}

void BulletBackend::command_speedl(const Vec6& twist_base, double accel_m_per_s2) {
  target_twist_ = twist_base;
  sim_.world().set_speedl(twist_base, accel_m_per_s2);
}

void BulletBackend::command_stop(double decel_m_per_s2) {
  target_twist_.setZero();
  sim_.world().set_speedl(Vec6::Zero(), decel_m_per_s2);
}

void BulletBackend::command_gripper(bool close, double force_N, double /*speed_m_per_s*/) {
  World& w = sim_.world();
  if (!close && w.truth().held_payload() == block_ && releases_ < layers_) release_pending_ = true;
  w.set_gripper(close, force_N);
}

}  // namespace wabench::harness
