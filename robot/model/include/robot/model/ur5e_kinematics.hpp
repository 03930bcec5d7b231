#pragma once
/// UR5e kinematics in the controller's `base` frame, the frame RTDE poses are in (= standard DH
/// frame 0; the ROS `base_link` is `base` turned by pi about z). The flange frame is DH frame 6 =
/// URDF `tool0` = RTDE's tool flange; the UR5e's wrist F/T sensor frame coincides with it.
///
/// Standard DH: T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), with Universal Robots' published
/// nominal UR5e parameters (no per-robot calibration).
///
/// Real-time safety: everything here uses fixed-size Eigen types and std::array and never
/// allocates. Errors: a function throws std::invalid_argument (whose message allocates) only for a
/// bad argument — a non-finite joint vector, pose, Jacobian or twist, a seed outside the joint
/// limits, or a negative damping. Check inputs at the edge; in the loop, finite inputs never throw.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace wabench::robot {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline constexpr std::size_t kNumJoints = 6;
inline constexpr double kPi = 3.14159265358979323846;

/// One row of a standard DH table: T_{i-1,i} = Rz(q_i) Tz(d_m) Tx(a_m) Rx(alpha_rad).
struct DhRow {
  /// offset along z_{i-1} [m]
  double d_m;
  /// length along x_i [m]
  double a_m;
  /// twist about x_i [rad]
  double alpha_rad;
};

/// UR5e standard DH table, row i-1 = joint i (d1, a2, a3, d4, d5, d6 are the non-zero lengths).
inline constexpr std::array<DhRow, kNumJoints> kUr5eDh{{
    {0.1625, 0.0, kPi / 2.0},
    {0.0, -0.425, 0.0},
    {0.0, -0.3922, 0.0},
    {0.1333, 0.0, kPi / 2.0},
    {0.0997, 0.0, -kPi / 2.0},
    {0.0996, 0.0, 0.0},
}};

/// Per-joint limits, index 0 = shoulder_pan ... 5 = wrist_3.
struct JointLimits {
  /// lower position limit [rad]
  std::array<double, kNumJoints> position_min_rad;
  /// upper position limit [rad]
  std::array<double, kNumJoints> position_max_rad;
  /// speed limit, both directions [rad/s]
  std::array<double, kNumJoints> velocity_max_rad_s;
  /// torque limit, both directions [N m]
  std::array<double, kNumJoints> torque_max_Nm;
};

/// UR5e limits as UR publishes them (e-Series specification; the joint_limits.yaml of UR's ROS
/// description): +-2 pi on every joint, 180 deg/s, 150 N m (joints 1-3), 28 N m (4-6).
inline constexpr JointLimits kUr5eJointLimits{
    {-2.0 * kPi, -2.0 * kPi, -2.0 * kPi, -2.0 * kPi, -2.0 * kPi, -2.0 * kPi},
    {2.0 * kPi, 2.0 * kPi, 2.0 * kPi, 2.0 * kPi, 2.0 * kPi, 2.0 * kPi},
    {kPi, kPi, kPi, kPi, kPi, kPi},
    {150.0, 150.0, 150.0, 28.0, 28.0, 28.0},
};

/// Joint names as in the URDF (robot/model/urdf/ur5e_2f140.urdf) and UR's ROS description.
inline constexpr std::array<std::string_view, kNumJoints> kUr5eJointNames{
    "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
    "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint",
};

/// Geometry of the 2F-140-class gripper in the URDF, in the flange (tool0) frame.
struct GripperGeometry {
  /// flange to TCP (midway between the pads), along flange z [m]
  double tcp_z_m;
  /// travel of each pad, 0 = open [m]
  double pad_travel_m;
  /// gap between the pad faces when open = the gripper's stroke [m]
  double stroke_m;
  /// gripper body mass [kg]
  double body_mass_kg;
  /// gripper body CoM along flange z [m]
  double body_com_z_m;
  /// mass of one pad [kg]
  double pad_mass_kg;
};

/// The gripper in ur5e_2f140.urdf (a test keeps the two in step).
inline constexpr GripperGeometry kGripper2f140{0.200, 0.070, 0.140, 1.0, 0.060, 0.05};

/// T_flange_tcp of kGripper2f140: a pure translation tcp_z_m along flange z.
Eigen::Isometry3d gripper_flange_to_tcp();

/// Poses of DH frames 0..6 in base: [0] = base (identity), [i] = frame i, [6] = flange.
using JointFrames = std::array<Eigen::Isometry3d, kNumJoints + 1>;

/// T_base_flange for joint angles q_rad [rad]; throws std::invalid_argument if q_rad is not finite.
Eigen::Isometry3d forward_kinematics(const Vector6d& q_rad);

/// T_base_tcp = T_base_flange(q_rad) * T_flange_tcp; throws if q_rad or T_flange_tcp is not finite.
Eigen::Isometry3d forward_kinematics(const Vector6d& q_rad, const Eigen::Isometry3d& T_flange_tcp);

/// T_base_frame_i for i = 0..6 (joint i+1 turns about z of frame i); throws if q_rad is not finite.
JointFrames joint_frames(const Vector6d& q_rad);

/// Geometric Jacobian of the flange origin: [v_flange_base (m/s); omega_base (rad/s)] = J qd,
/// both in base axes; throws if q_rad is not finite.
Matrix6d geometric_jacobian(const Vector6d& q_rad);

/// Geometric Jacobian of the TCP point p_tcp_base = T_base_flange * T_flange_tcp.translation();
/// the angular rows equal the flange's. Throws if q_rad or T_flange_tcp is not finite.
Matrix6d geometric_jacobian(const Vector6d& q_rad, const Eigen::Isometry3d& T_flange_tcp);

/// Up to eight inverse-kinematics solutions; only q_rad[0 .. count) are valid.
struct IkSolutions {
  static constexpr std::size_t kMaxSolutions = 8;
  /// joint angles [rad], each wrapped to [-pi, pi)
  std::array<Vector6d, kMaxSolutions> q_rad{};
  /// number of valid entries, 0 if the pose is out of reach
  std::size_t count = 0;
};

/// Analytic UR5e IK (shoulder left/right x wrist up/down x elbow up/down) for T_base_flange.
/// Every returned solution reproduces the pose (checked by FK to 1e-6 m / 1e-6 rad). At a wrist
/// singularity (sin q5 = 0) q6 is not determined: q6_if_singular_rad [rad] is used and q4 absorbs
/// the rest. Throws std::invalid_argument if T_base_flange or q6_if_singular_rad is not finite.
IkSolutions inverse_kinematics(const Eigen::Isometry3d& T_base_flange,
                               double q6_if_singular_rad = 0.0);

/// IK for a TCP pose: solves for T_base_flange = T_base_tcp * T_flange_tcp^-1. Throws as above.
IkSolutions inverse_kinematics(const Eigen::Isometry3d& T_base_tcp,
                               const Eigen::Isometry3d& T_flange_tcp,
                               double q6_if_singular_rad = 0.0);

/// The solution nearest q_seed_rad [rad] (Euclidean in joint space), each joint first moved by a
/// multiple of 2 pi to the equivalent angle nearest the seed within kUr5eJointLimits; nullopt if
/// there is none. Throws if q_seed_rad is not finite or outside the position limits.
std::optional<Vector6d> closest_solution(const IkSolutions& solutions, const Vector6d& q_seed_rad);

/// Damped least squares: qd [rad/s] = J^T (J J^T + damping_lambda^2 I)^-1 twist, twist =
/// [v (m/s); omega (rad/s)] in the Jacobian's axes. damping_lambda >= 0 acts on linear and
/// angular rows alike; 0 is the plain inverse and fails at a singularity. |qd| <= |twist| /
/// (2 damping_lambda). Throws if jacobian or twist is not finite or damping_lambda is negative or
/// not finite.
Vector6d damped_least_squares(const Matrix6d& jacobian, const Vector6d& twist,
                              double damping_lambda);

}  // namespace wabench::robot
