#pragma once
/// RobotBackend over the Bullet simulation of a trial config: the SimulatedUr5e run_trial uses
/// (harness/trial/simulated_ur5e.hpp), one World::step_control() per 2 ms cycle, so `wabench
/// serve` and `wabench run` simulate the same robot, sensor noise stream included.
///
/// - speedl goes to the world's UR-like servo; stopl is speedl to zero at the stop deceleration
///   (linear and angular parts, as the servo ramps both at the one acceleration).
/// - The gripper gets the commanded grip force (World::set_gripper clamps it to 10-125 N); the
///   finger speed is the scene's (scene.finger_speed_m_per_s), the commanded one is ignored.
/// - The snapshot is sampled through the sensor model once per cycle (and once at construction,
///   time 0), like run_trial's loop. actual_TCP_force is the raw wrench turned into base axes
///   (no payload compensation); target_q is the servo's joint setpoint, target_qd the actual qd.
/// - Stacking: after each release (the gripper commanded open while it held the current block,
///   and the pads let go) a fresh block is added at the pick location, until
///   controller.placement.layers blocks exist. run_trial adds it when the controller moves to
///   the next layer instead; the block waits on the table either way.
///
/// Throws std::invalid_argument from the constructor for a scene the world cannot build or a
/// control period other than 2 ms. Used from one thread at a time (RobotBackend's contract).

#include "harness/trial/simulated_ur5e.hpp"
#include "harness/virtual_robot/robot_backend.hpp"

namespace wabench::harness {

class BulletBackend final : public RobotBackend {
 public:
  /// The simulated UR5e of `config` (its scene, sensor, trial.seed and trial.objects), at rest,
  /// gripper open, the first block on the table.
  explicit BulletBackend(const TrialConfig& config);

  void step_cycle() override;
  double timestamp_s() const override;
  RobotSnapshot snapshot() override;
  void command_speedl(const Vec6& twist_base, double accel_m_per_s2) override;
  void command_stop(double decel_m_per_s2) override;
  void command_gripper(bool close, double force_N, double speed_m_per_s) override;

  /// The simulation (read it only while no server is running this backend).
  const SimulatedUr5e& sim() const { return sim_; }
  /// Blocks released so far.
  int releases() const { return releases_; }
  /// Twist speedl or stopl currently asks for [m/s, rad/s].
  const Vec6& target_twist() const { return target_twist_; }

 private:
  void update_snapshot();

  SimulatedUr5e sim_;
  int layers_ = 1;
  int block_ = 0;  // payload id of the current layer's block
  int releases_ = 0;
  bool release_pending_ = false;
  Vec6 target_twist_ = Vec6::Zero();
  controller::ControllerInput in_;
  RobotSnapshot snapshot_;
  long long cycles_ = 0;
};

}  // namespace wabench::harness
