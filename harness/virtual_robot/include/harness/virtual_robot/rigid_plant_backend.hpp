#pragma once
/// RobotBackend over harness::RigidPlant, the physics-free plant, for tests of the virtual UR5e.
///
/// The commanded twist ramps towards the speedl target at the speedl acceleration (linear and
/// angular parts each limited by `a` in norm, as speedl's aRot defaults to a) and down to zero at
/// the stop deceleration; the plant then follows it through its first-order lag. RigidPlant has
/// no joints: actual_q reports a fixed pose (0, -1.57, 1.57, -1.57, -1.57, 0) and actual_qd zero.
/// The gripper's force and speed are ignored (the plant's finger speed applies). actual_TCP_force
/// is the raw wrench's force and torque turned into base axes (no payload compensation).

#include "harness/rigid_plant/rigid_plant.hpp"
#include "harness/virtual_robot/robot_backend.hpp"

namespace wabench::harness {

/// A RigidPlant stepped in 2 ms cycles behind the RobotBackend interface.
class RigidPlantBackend final : public RobotBackend {
 public:
  /// Plant built from `params`; at rest, gripper open.
  explicit RigidPlantBackend(const RigidPlantParams& params = {});

  void step_cycle() override;
  double timestamp_s() const override;
  RobotSnapshot snapshot() override;
  void command_speedl(const Vec6& twist_base, double accel_m_per_s2) override;
  void command_stop(double decel_m_per_s2) override;
  void command_gripper(bool close, double force_N, double speed_m_per_s) override;

  /// The plant (read it only while no server is running this backend).
  const RigidPlant& plant() const { return plant_; }
  /// Twist currently sent to the plant, after ramping [m/s, rad/s].
  const Vec6& commanded_twist() const { return command_.twist_base; }

 private:
  RigidPlant plant_;
  controller::ControllerOutput command_;
  Vec6 target_twist_ = Vec6::Zero();
  double ramp_m_per_s2_ = 0.0;  // <= 0: jump to the target
  long long cycles_ = 0;
};

}  // namespace wabench::harness
