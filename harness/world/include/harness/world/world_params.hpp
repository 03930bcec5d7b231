#pragma once
/// Parameters of the Bullet world: physics step and solver, the arm's servo, the gripper, the
/// payload, the table and the support bar. Frames: `base` is the UR controller's Base frame (the
/// one RTDE poses are in); the world frame of the simulation coincides with it, z up, gravity -z.

#include <Eigen/Core>
#include <array>
#include <string>

#include "controller/field_rules.hpp"
#include "controller/params.hpp"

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

  /// physics step [s]; must divide the control period into an integer number of steps
  double physics_dt_s = 0.002;
  /// control period [s]: one speedl per period. In a trial config it is the controller's
  /// (controller.safety.nominal_period_s); the virtual UR5e sets its 2 ms servo cycle.
  double control_period_s = controller::kControlPeriod_s;
  /// constraint-solver iterations per physics step
  int solver_iterations = 40;
  /// the solver stops iterating early when no row's impulse changed by more than this in an
  /// iteration (converged: 1e-8 N s is 5 uN at 2 ms); 0 runs all solver_iterations [N s]
  double solver_tolerance_N_s = 1e-8;
  /// SOLVER_USE_ARTICULATED_WARMSTARTING: warm-starts multibody contact and motor rows
  bool articulated_warm_starting = true;
  /// gravitational acceleration [m/s^2], along -z of base
  double gravity_m_per_s2 = 9.81;

  /// pad contact stiffness [N/m]; soft pads (about 1e5) hold a friction grasp, rigid contacts at a
  /// 2 ms step lose the payload even at mu 0.5
  double pad_contact_stiffness_N_per_m = 1.0e5;
  /// pad contact damping [N s/m]
  double pad_contact_damping_N_s_per_m = 200.0;
  /// scale of the pads' contact face (both sides across the closing axis), (0, 1]. Bullet
  /// touches a flat pad at its four corners, which resists torsion like a pad of radius
  /// rho_corner instead of a uniform-pressure pad's mean radius rho_bar (1.86 times more for the
  /// 22 x 38 mm pad): with the URDF's pad (1) an 80 mm off-centre 1 kg block at 100 N sticks from
  /// mu 0.21 where the real pad (grasp_friction.hpp, elliptic limit surface) needs 0.338.
  /// Calibrated: 0.62, fitted by scanning the scale (0.58 / 0.62 / 0.66 / 0.70) and pad friction
  /// (steps of 0.01-0.04) for the smallest mu that turns the block < 1 deg in a 1 s hold with the
  /// creep law off, default physics. At 0.62 the simulated gross-slip threshold is 0.338 (model
  /// 0.338) for 80 mm / 100 N, 0.208 (model 0.215) for 50 mm / 100 N, 0.564 (model 0.564) for
  /// 80 mm / 60 N, and 0.328 with 200 solver iterations (tests/harness_world). The geometric
  /// guess 1 / 1.86 = 0.534 overshoots (0.38-0.42).
  double pad_footprint_scale = 0.62;
  /// pad-object friction coefficient
  double pad_friction = 0.8;
  /// Grasp creep (micro-slip) law, modelled on purpose (Bullet's own creep is unconverged
  /// friction and vanishes with more solver iterations). Every physics step, from the contact
  /// loads the two pads put on the held payload, summed (normal N = N_1 + N_2, tangential force f,
  /// torque tau about the closing axis through the pads' midpoint), the grasp's load ratio on the
  /// real pads' elliptic limit surface lambda = sqrt((f / (mu N))^2 + (tau / (mu N rho_bar))^2)
  /// (rho_bar the mean radius of the URDF pad face, 11.7 mm for 38 x 22 mm; mu = pad_friction;
  /// summed so that how the solver shares the load between the pads does not matter; it equals
  /// grasp_friction.hpp's per-pad ratio for a symmetric grasp) gives the creep rate
  ///   rate = min(creep_max_rate, k_creep (lambda - lambda_0) / max(1e-3, 1 - lambda))
  /// for lambda > lambda_0 (none below),
  /// and the payload is moved by it relative to the pads (rotation about the closing axis and a
  /// slide along the tangential load, the direction normal to the limit surface, against the
  /// friction; the contact anchors move with the pads). The motion changes the CoM lever and so
  /// the contact loads: it shows in the wrench like real slip. Gross slip (lambda >= 1) is
  /// Bullet's friction on the calibrated pad footprint. Default k_creep 0.01 rad/s: for the 1 kg,
  /// 80 mm, 100 N hold (gross slip at mu 0.338, creep from mu 0.338 / 0.75 = 0.451) 0.16 deg/s
  /// at mu 0.42, 0.35 at 0.40, 0.72 at 0.38, 1.7 at 0.36 (a few degrees over a transport).
  /// Deterministic and independent of the solver iterations (the loads of a sticking grasp are
  /// its equilibrium loads). 0 turns the creep off. [rad/s]
  double creep_rate_gain_rad_per_s = 0.01;
  /// lambda_0: the load ratio where creep starts, [0, 1)
  double creep_onset_load_ratio = 0.75;
  /// cap of the creep rate [rad/s]
  double creep_max_rate_rad_per_s = 0.5;
  /// Contact-state switching of a sticking grasp (kinematic arm only): once the held payload's
  /// load ratio (the creep law's lambda) has stayed below 0.9 x creep_onset_load_ratio for 50 ms,
  /// the pads still and the payload moving with them, and nothing but the pads within 1 mm plus
  /// the way its corners go in 20 ms of its bounding box, the payload is carried rigidly by the
  /// gripper (its pad contacts tracked but not solved; the pads hold where they stopped). Each step
  /// its load on the pads follows from its motion (Newton-Euler) and gives lambda with the normal
  /// force the motors' squeeze, 2 grip_force_N; the contacts resume, warm-started with their last
  /// impulses, when lambda passes the creep onset, anything comes that near, or the gripper is
  /// commanded. Below the onset the creep law turns nothing, so the grasp is the same; the solver's
  /// rows for eight pad contacts go.
  bool grasp_stick_switching = true;
  /// A payload that has rested for 0.5 s (below 1 mm/s and 5 mrad/s; 50 ms if it has not moved
  /// since it was spawned at rest) with no movable collider (pad, arm link, awake payload)
  /// within 1 cm of its bounding box sleeps: it becomes a static
  /// object, which the solver and the integrator skip, until one comes that near. Nothing but
  /// gravity and its supports acts on it then, so it would have stayed where it is. A block
  /// waiting on the table costs the step about as much as the rest of the scene without it.
  bool sleep_resting_payloads = true;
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
  /// Throws std::invalid_argument naming the field (scene.<key>), its value and what was
  /// expected: each listed field's rule, then the checks relating fields.
  void validate() const;
};

// ---- field lists with their rules (the config's "scene" section; found by ADL) ---------------
// Not listed, so not config keys: urdf_path, gripper_enabled, control_period_s (the
// controller's), servo_position_gain, payload.start; validate() checks them.

template <typename V>
void visit(V& v, PayloadSpec& p) {
  v("size_m", p.size_m, fields::kPositive);
  v("mass_kg", p.mass_kg, fields::kPositive);
  v("com_offset_block_m", p.com_offset_block_m);  // within the block: validate()
  v("grasp_point_m", p.grasp_point_m);            // on the block: validate()
  v("table_position_base_m", p.table_position_base_m);
}
template <typename V>
void visit(V& v, WorldParams& p) {
  using fields::kNonNegative;
  using fields::kPositive;
  v("arm_mode", p.arm_mode);
  v("physics_dt_s", p.physics_dt_s, fields::above_up_to(0.0, 0.01, "a step in (0, 0.01] s"));
  v("solver_iterations", p.solver_iterations, fields::range(1, 10000, "1..10000"));
  v("solver_tolerance_N_s", p.solver_tolerance_N_s, kNonNegative);
  v("articulated_warm_starting", p.articulated_warm_starting);
  v("gravity_m_per_s2", p.gravity_m_per_s2, kNonNegative);
  v("pad_contact_stiffness_N_per_m", p.pad_contact_stiffness_N_per_m, kPositive);
  v("pad_contact_damping_N_s_per_m", p.pad_contact_damping_N_s_per_m, kNonNegative);
  v("pad_footprint_scale", p.pad_footprint_scale, fields::above_up_to(0.0, 1.0, "(0, 1]"));
  v("pad_friction", p.pad_friction, fields::range(0.0, 10.0, "0..10"));
  v("creep_rate_gain_rad_per_s", p.creep_rate_gain_rad_per_s, kNonNegative);
  v("creep_onset_load_ratio", p.creep_onset_load_ratio, fields::from_below(0.0, 1.0, "[0, 1)"));
  v("creep_max_rate_rad_per_s", p.creep_max_rate_rad_per_s, kPositive);
  v("grasp_stick_switching", p.grasp_stick_switching);
  v("sleep_resting_payloads", p.sleep_resting_payloads);
  v("table_friction", p.table_friction, fields::range(0.0, 10.0, "0..10"));
  v("joint_speed_max_rad_s", p.joint_speed_max_rad_s, kPositive);
  v("joint_accel_max_rad_s2", p.joint_accel_max_rad_s2, kPositive);
  v("dls_damping", p.dls_damping, kNonNegative);
  v("start_tcp_position_base_m", p.start_tcp_position_base_m);
  v("start_tcp_rotvec_base_rad", p.start_tcp_rotvec_base_rad);
  v("grip_force_N", p.grip_force_N, fields::range(10.0, 125.0, "10..125 N"));
  v("finger_speed_m_per_s", p.finger_speed_m_per_s,
    fields::above_up_to(0.0, 0.25, "(0, 0.25] m/s"));
  v("table_top_z_m", p.table_top_z_m);
  v("table_center_xy_base_m", p.table_center_xy_base_m);
  v("table_size_xy_m", p.table_size_xy_m, kPositive);
  v("table_thickness_m", p.table_thickness_m, kPositive);
  v("bar_enabled", p.bar_enabled);
  v("bar_center_xy_base_m", p.bar_center_xy_base_m);
  v("bar_width_m", p.bar_width_m, kPositive);
  v("bar_length_m", p.bar_length_m, kPositive);
  v("bar_top_z_m", p.bar_top_z_m);  // above the table when the bar is enabled: validate()
  v("payload", p.payload);
}

inline const std::array<fields::EnumName<ArmMode>, 2>& enum_table(ArmMode) {
  static const std::array<fields::EnumName<ArmMode>, 2> t{
      {{ArmMode::kMultibody, "multibody"}, {ArmMode::kKinematic, "kinematic"}}};
  return t;
}

}  // namespace wabench::harness
