#pragma once
/// The Bullet world: a UR5e built from the URDF (urdfdom; frame-only links merged, fixed-joint
/// chains merged into one body, the sensor mount kept as a joint) as a btMultiBody, a UR-like
/// speedl servo, a 2F-140-class gripper with coupled force-limited pads, an off-centre box
/// payload, a table and a narrow support bar; double precision (BT_USE_DOUBLE_PRECISION).
///
/// Servo (src/servo.hpp): every physics step the commanded twist ramps toward the speedl
/// target, damped least squares on the TCP Jacobian gives joint speeds, limited in acceleration
/// and speed, and the joint setpoint is integrated. ArmMode says how the arm follows it
/// (kKinematic by default).
///
/// Wrench convention (README): the sensor reports what the bodies beyond it (gripper body, pads
/// and whatever touches them) exert ON the robot, in the sensor (= flange, tool0) frame, torque
/// about the sensor origin. It is computed from the physics (src/wrench.hpp: contact impulses
/// and Newton-Euler of those bodies), not from btMultiBodyJointFeedback, which is kept only as a
/// static cross-check (WorldTruth::joint_feedback_wrench_sensor). The accelerometer is the
/// specific force a - g of the sensor origin.
///
/// Defaults (physics_dt_s 2 ms, 40 iterations, articulated warm starting, kinematic arm) are the
/// fastest setting that passes every test in tests/harness_world (with 20 iterations the pads
/// never settle on the block and the stick threshold of an off-centre hold more than doubles;
/// 30 shift it by 4-16 %); bench_world measures them.
///
/// Grasp: Bullet's friction on soft, force-limited pads whose contact face is calibrated
/// (WorldParams::pad_footprint_scale 0.62) so that gross slip of an off-centre payload starts
/// where the uniform-pressure pad model of harness/analysis/grasp_friction.hpp says (within a
/// few per cent at 80 mm / 100 N, 50 mm / 100 N and 80 mm / 60 N), and moves 3 % with 5 times
/// the solver iterations. Micro-slip below that is not left to the solver (Bullet's own creep is
/// unconverged friction): a creep law on the grasp's load ratio (src/creep_law.hpp) moves the
/// held payload relative to the pads (WorldParams::creep_rate_gain_rad_per_s), and the wrench
/// follows the creeping pose.
///
/// Contact modes: shortcuts that avoid solving contacts where the result is known, each a unit
/// of its own that states what it leaves out, with the key that turns it off: rigid carriage of
/// a sticking grasp (src/rigid_grasp.hpp, WorldParams::grasp_stick_switching), sleeping resting
/// payloads (src/payload_sleep.hpp, WorldParams::sleep_resting_payloads) and, in kinematic mode,
/// the arm's membership in the Bullet world (src/arm_membership.hpp; no key of its own: the arm
/// is in whenever a payload is near it). A new contact model is a new unit called from
/// World::step_physics.
///
/// Ground truth (payloads' poses, held payload, pad normal forces, creep angle, contact modes'
/// state, placement verdict) is in WorldTruth (World::truth()), for metrics and tests, never for
/// the controller.
///
/// Throws std::invalid_argument from the constructor (bad parameters, unreadable URDF,
/// unreachable start pose). Stepping does not throw; it is not real-time safe (Bullet allocates).
/// Deterministic: the same parameters and commands give the same trajectory bit for bit. One
/// World per thread.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "harness/world/world_params.hpp"

namespace wabench::harness {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// What the gripper reports (like a Robotiq status).
struct GripperState {
  /// gap between the pad faces [m]
  double width_m = 0.0;
  /// no object detected, and a pad moves faster than 1 mm/s or the setpoint still travels
  bool moving = false;
  /// the pads stopped on an object before closing fully
  bool object_detected = false;
  /// last command was close
  bool closing = false;
};

/// Ground truth of the payload (for metrics only, never for the controller).
struct PayloadTruth {
  /// pose of the block frame (geometric centre, block axes) in base
  Eigen::Isometry3d T_base_block = Eigen::Isometry3d::Identity();
  /// pose of the block frame in the pad frame (midpoint of the pad centres, gripper axes): slip
  Eigen::Isometry3d T_pads_block = Eigen::Isometry3d::Identity();
  /// CoM in base [m]
  Eigen::Vector3d com_base_m = Eigen::Vector3d::Zero();
  /// linear velocity of the CoM in base [m/s]
  Eigen::Vector3d velocity_base_m_per_s = Eigen::Vector3d::Zero();
  /// true mass [kg]
  double mass_kg = 0.0;
  /// true CoM minus geometric centre, block axes [m]
  Eigen::Vector3d com_offset_block_m = Eigen::Vector3d::Zero();
  /// inertia about the CoM, block axes, as the physics uses it [kg m^2]
  Eigen::Matrix3d inertia_com_block_kg_m2 = Eigen::Matrix3d::Zero();
};

/// A point mass summary of one rigid body (ground truth).
struct MassPoint {
  double mass_kg = 0.0;
  Eigen::Vector3d com_base_m = Eigen::Vector3d::Zero();
};

/// Where a block placed like PayloadStart::kOnTable at spec.table_position_base_m rests: its
/// geometric centre, base frame (block axes along the base axes).
Eigen::Vector3d resting_block_centre_base(const WorldParams& params, const PayloadSpec& spec);

namespace detail {
struct WorldState;
}

/// Read-only ground truth of a World: what the physics knows and a robot would not. For the
/// metrics and the tests only, never for the controller. Valid as long as its World lives; it
/// reflects the last physics step (or control period, where stated).
class WorldTruth {
 public:
  explicit WorldTruth(const detail::WorldState& state) : state_(&state) {}

  /// whether a payload exists
  bool has_payload() const;
  /// number of payloads
  int payload_count() const;
  /// payload ground truth of payload 0; zeros without a payload
  PayloadTruth payload_truth() const;
  /// ground truth of payload `id`; zeros for an id out of range
  PayloadTruth payload_truth(int id) const;
  /// normal contact force on the left and right pad [N], last physics step (ground truth of the
  /// grip force)
  const std::array<double, 2>& pad_normal_forces() const;
  /// id of the payload that touches both pads with more than 1 N each in the last physics step
  /// (the first such id), or -1
  int held_payload() const;
  /// total angle the grasp creep law turned the held payload relative to the pads so far [rad]
  /// (WorldParams::creep_rate_gain_rad_per_s; zero with the creep off)
  double creep_angle_rad() const;
  /// whether the held payload is carried rigidly, its grasp sticking with margin
  /// (WorldParams::grasp_stick_switching)
  bool grasp_rigid() const;
  /// whether payload `id` sleeps (WorldParams::sleep_resting_payloads); false out of range
  bool payload_asleep(int id) const;
  /// Physics verdict of a placement. True when payload `id` (a) is at rest: it moved less than
  /// 1 mm and 0.01 rad since a pose snapshot 0.5-1 s old (before two snapshots exist: CoM speed
  /// below 5 mm/s and angular speed below 0.05 rad/s); (b) is level: the angle between its block z
  /// axis and base z is below tolerance_deg; (c) touches (contact distance below 1 mm) neither the
  /// table nor the gripper; and (d) touches the support bar, or touches a payload whose centre is
  /// lower and which itself satisfies (a)-(d) (a stack standing on the bar). False without a bar
  /// or for an id out of range. Uses the contacts of the last physics step.
  bool resting_on_support(int id, double tolerance_deg = 5.0) const;
  /// gripper body and the two pads (everything beyond the sensor but the payload); empty
  /// without the gripper
  std::vector<MassPoint> gripper_mass_points() const;
  /// the wrench of World::wrench_sensor() from btMultiBodyJointFeedback at the sensor mount: a
  /// static cross-check only, right only while the pads' joint axis is horizontal (Bullet does
  /// not write motor and gear forces back); zero in kinematic mode, where no joint carries the
  /// gripper
  Vector6d joint_feedback_wrench_sensor() const;

 private:
  const detail::WorldState* state_;
};

/// The facade: commands in, one step at a time, what a UR5e and its sensors would report out;
/// ground truth through truth(). The units behind it (harness/world/src/): world_build (URDF ->
/// Bullet), servo (arm and gripper), wrench, grasp (held payload and its loads), creep_law, and
/// the contact modes rigid_grasp, payload_sleep and arm_membership.
class World {
 public:
  explicit World(const WorldParams& params);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// UR speedl: track twist_base = [v (m/s); omega (rad/s)] of the TCP in base axes, ramping the
  /// commanded twist at accel_m_per_s2 (m/s^2 on v, rad/s^2 on omega). Stays until replaced.
  void set_speedl(const Vector6d& twist_base, double accel_m_per_s2);
  /// Closes (true) or opens (false) the gripper at the finger speed, with the grip force limit.
  void set_gripper(bool close);
  /// The same with a new grip force, clamped to 10-125 N [N] (a non-finite force is ignored).
  void set_gripper(bool close, double grip_force_N);
  /// One control period: control_period_s / physics_dt_s physics steps, the joint setpoint
  /// integrated in every one.
  void step_control();
  /// One physics step.
  void step_physics();
  /// Spawns another box payload at rest and returns its id (the one of WorldParams::payload, if
  /// any, is id 0; ids count up in the order of creation). `spec.start` kOnTable or kNone: the
  /// block is placed like PayloadStart::kOnTable at `spec.table_position_base_m` (on the bar if
  /// its footprint overlaps it, else on the table; nothing checks for other blocks there).
  /// kInGripper is only allowed for the first payload of a world with the gripper. Throws
  /// std::invalid_argument on a bad spec (like WorldParams::validate()). Payloads collide with
  /// each other, so they can be stacked.
  int add_payload(const PayloadSpec& spec);

  /// simulated time [s]
  double time_s() const;
  /// actual joint angles [rad] and speeds [rad/s], shoulder_pan first
  Vector6d q_rad() const;
  Vector6d qd_rad_per_s() const;
  /// the servo's joint setpoint [rad]
  const Vector6d& q_setpoint_rad() const;
  /// true TCP pose in base, from the physics
  Eigen::Isometry3d tcp_pose_base() const;
  /// true sensor (flange) pose in base, from the physics
  Eigen::Isometry3d sensor_pose_base() const;
  /// true TCP twist [v; omega] in base axes [m/s; rad/s]
  Vector6d tcp_twist_base() const;
  /// wrench ON the robot [f (N); tau about the sensor origin (N m)], sensor axes, noise-free:
  /// mean over the physics steps of the last step_control() (after a lone step_physics(), that
  /// step's)
  const Vector6d& wrench_sensor() const;
  /// true specific force (a - g) of the sensor origin, sensor axes [m/s^2], averaged like
  /// wrench_sensor()
  const Eigen::Vector3d& specific_force_sensor() const;
  /// gripper status
  GripperState gripper_state() const;
  /// the parameters in use
  const WorldParams& params() const { return params_; }
  /// ground truth (payloads, grasp, contact modes): for metrics and tests only
  const WorldTruth& truth() const { return truth_; }

 private:
  WorldParams params_;
  std::unique_ptr<detail::WorldState> state_;
  WorldTruth truth_;
};

}  // namespace wabench::harness
