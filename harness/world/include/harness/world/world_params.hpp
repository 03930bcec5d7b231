#pragma once
/// Parameters of the Bullet world: physics step and solver, the arm's servo, the gripper, the
/// payload, the table and the support bar. Frames: `base` is the UR controller's Base frame (the
/// one RTDE poses are in); the world frame of the simulation coincides with it, z up, gravity -z.

#include <Eigen/Core>
#include <string>

namespace wabench::harness {

/// How the arm moves. Both pass every validation test (static wrench, Newton-Euler under
/// acceleration, speedl tracking, grasp, balance); the kinematic arm is about twice as fast with
/// a gripped payload (bench_world), so it is the default.
enum class ArmMode {
  /// the six arm links are btMultiBody links driven by position/velocity joint motors with the
  /// UR5e torque limits; the gripper is part of the same multibody
  kMultibody,
  /// the arm links are kinematic btMultiBody links that follow the servo setpoint exactly (a
  /// UR5e is a stiff position servo; payload loads do not deflect it and torque limits are not
  /// modelled); the gripper is a multibody of its own whose kinematic base follows the flange,
  /// with dynamic pads, and the payload is dynamic
  kKinematic,
};

/// Where the payload starts.
enum class PayloadStart {
  /// no payload in the world
  kNone,
  /// at rest at `PayloadSpec::table_position_base_m`, long axis along base x: on the support
  /// bar if its footprint overlaps the bar, else on the table
  kOnTable,
  /// between the open pads of the gripper at the start pose, grasp point at the TCP; the
  /// gripper is commanded closed at construction
  kInGripper,
};

/// A box payload whose centre of mass is off its geometric centre. Block frame: origin at the
/// geometric centre, x along the longest side. The mass distribution is a uniform box plus a
/// point mass placed so that the CoM lands at `com_offset_block_m`; the inertia follows from it.
struct PayloadSpec {
  /// edge lengths along block x, y, z [m]
  Eigen::Vector3d size_m{0.300, 0.040, 0.040};
  /// total mass [kg]
  double mass_kg = 1.0;
  /// CoM minus geometric centre, block axes [m]; must lie within 90 % of the half extents
  Eigen::Vector3d com_offset_block_m = Eigen::Vector3d::Zero();
  /// position along block x of the grasp point (where the TCP grips), from the centre [m]
  double grasp_point_m = 0.0;
  /// where the block starts
  PayloadStart start = PayloadStart::kNone;
  /// geometric centre of the block when it starts on the table, base frame [m]; z is ignored
  /// (the block rests on the table top or the bar)
  Eigen::Vector3d table_position_base_m{0.0, 0.680, 0.0};
};

/// All parameters of `World`; `validate()` throws std::invalid_argument naming the bad field.
struct WorldParams {
  /// URDF of the arm with sensor and gripper
  std::string urdf_path;
  /// arm dynamics model
  ArmMode arm_mode = ArmMode::kKinematic;
  /// with the gripper (false: the bare arm, no wrench, for benchmarks)
  bool gripper_enabled = true;

  /// physics step [s]; must divide the 2 ms control period into an integer number of steps
  double physics_dt_s = 0.002;
  /// control period of the UR servo [s]
  double control_period_s = 0.002;
  /// constraint-solver iterations per physics step
  int solver_iterations = 40;
  /// SOLVER_USE_ARTICULATED_WARMSTARTING: warm-starts multibody contact and motor rows
  bool articulated_warm_starting = true;
  /// gravitational acceleration [m/s^2], along -z of base
  double gravity_m_per_s2 = 9.81;

  /// pad contact stiffness [N/m] (soft pads hold a friction grasp, bullet-notes.md)
  double pad_contact_stiffness_N_per_m = 1.0e5;
  /// pad contact damping [N s/m]
  double pad_contact_damping_N_s_per_m = 200.0;
  /// scale of the pads' contact face (both sides across the closing axis), (0, 1]. Bullet
  /// touches a flat pad at its four corners, which resists torsion like a pad of radius
  /// rho_corner instead of a uniform-pressure pad's mean radius rho_mean (1.86 times more for the
  /// 22 x 38 mm pad): an 80 mm off-centre 1 kg block at 100 N sticks from mu 0.21 where a real
  /// pad needs 0.34. 1 / that ratio (0.534) moves the threshold to 0.40-0.42, within a quarter
  /// of the real pad's. 1 keeps the URDF's pad.
  double pad_footprint_scale = 1.0;
  /// pad-object friction coefficient
  double pad_friction = 0.8;
  /// object-table and object-bar friction coefficient
  double table_friction = 0.5;

  /// joint speed limit of the servo, every joint [rad/s]
  double joint_speed_max_rad_s = 3.14159265358979323846;
  /// joint acceleration limit of the servo, every joint [rad/s^2]
  double joint_accel_max_rad_s2 = 40.0;
  /// damping of the damped-least-squares inverse of the TCP Jacobian (m and rad alike)
  double dls_damping = 0.002;
  /// fraction of the joint position error the joint motors remove per physics step (0, 1];
  /// kMultibody only
  double servo_position_gain = 1.0;

  /// start pose of the TCP, base frame [m]
  Eigen::Vector3d start_tcp_position_base_m{0.0, 0.680, 0.100};
  /// start orientation of the TCP, base frame, rotation vector [rad]; (pi, 0, 0) = tool down
  Eigen::Vector3d start_tcp_rotvec_base_rad{3.14159265358979323846, 0.0, 0.0};

  /// squeeze force of each pad when blocked, 10-125 N (2F-140 range) [N]
  double grip_force_N = 100.0;
  /// finger (pad) speed limit, each pad, at most 0.25 m/s [m/s]
  double finger_speed_m_per_s = 0.1;

  /// table top height, base z [m] (the paper's grasp TCP height -0.013 m minus half a 40 mm block)
  double table_top_z_m = -0.033;
  /// table centre x, y in base [m]
  Eigen::Vector2d table_center_xy_base_m{0.0, 0.500};
  /// table extent along base x, y [m]
  Eigen::Vector2d table_size_xy_m{1.600, 0.800};
  /// table thickness [m]
  double table_thickness_m = 0.050;

  /// whether the support bar exists
  bool bar_enabled = true;
  /// bar centre x, y in base [m] (the paper's place point)
  Eigen::Vector2d bar_center_xy_base_m{-0.300, 0.300};
  /// bar width along base x (the narrow side the CoM must land on) [m]
  double bar_width_m = 0.010;
  /// bar length along base y [m]
  double bar_length_m = 0.200;
  /// bar top height, base z [m]; the bar stands on the table top
  double bar_top_z_m = 0.0;

  /// the payload
  PayloadSpec payload;

  /// Defaults with urdf_path set to the project's ur5e_2f140.urdf.
  static WorldParams defaults();
  /// Throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
};

}  // namespace wabench::harness
