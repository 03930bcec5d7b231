#pragma once
/// Every gain, window, threshold and waypoint of the controller, as named fields with units.
///
/// Each struct's fields are listed once, with the rule each value must meet, in its visit()
/// below (controller/field_rules.hpp): the JSON reader and writer and validate() use that list.
/// `ControllerParams::validate()` throws std::invalid_argument naming the offending field, its
/// value and what was expected; it is kept apart from the computation and is called once, at
/// construction of the controller. Defaults are the paper's later setting (M = 4 kg, K = 300 N/m,
/// damping ratio 4 on x, y, z) and its seven waypoints.

#include <array>
#include <optional>
#include <string>

#include "controller/field_rules.hpp"
#include "controller/math.hpp"

namespace wabench::controller {

/// Translational admittance (eqs. 1-3), per base axis.
struct AdmittanceParams {
  Vec3 mass_kg{4.0, 4.0, 4.0};                  ///< virtual inertia M [kg]
  Vec3 stiffness_N_per_m{300.0, 300.0, 300.0};  ///< virtual stiffness K [N/m]
  Vec3 damping_ratio{4.0, 4.0, 4.0};            ///< zeta, B = 2 zeta sqrt(M K), unless overridden
  std::optional<Vec3> damping_N_s_per_m;        ///< explicit damping B [N s/m]; overrides the ratio
  double max_speed_m_per_s = 0.5;               ///< norm limit of the virtual velocity [m/s]
  double max_accel_m_per_s2 = 2.5;              ///< norm limit of the virtual acceleration [m/s^2]

  /// The damping B actually used [N s/m].
  Vec3 damping() const;
};

/// Orientation hold: w = gain * rotvec(R_target R_actual^T), rate-limited (Assumption 1).
struct OrientationParams {
  double gain_per_s = 2.0;                   ///< proportional gain [1/s]
  double max_angular_speed_rad_per_s = 0.5;  ///< norm limit of the commanded angular velocity
};

/// Where the accelerations used for mass, compensation and tool removal come from.
enum class AccelerationSource {
  kAccelerometer,       ///< actual_tool_accelerometer (specific force, sensor frame)
  kTcpSpeedDerivative,  ///< finite difference of actual_TCP_speed, plus gravity
};

/// Frame in which the robot reports ft_raw_wrench.
enum class WrenchFrame { kSensor, kBase };

/// The tool between flange and payload, and how the sensor is mounted.
struct ToolParams {
  Vec3 tcp_offset_m{0.0, 0.0, 0.2};       ///< TCP origin in the flange frame [m] (UR "TCP" setting)
  Vec3 tcp_rotvec_rad{0.0, 0.0, 0.0};     ///< rotation flange -> TCP, rotation vector [rad]
  Vec3 sensor_offset_m{0.0, 0.0, 0.0};    ///< sensor origin in the flange frame [m]
  Vec3 sensor_rotvec_rad{0.0, 0.0, 0.0};  ///< rotation flange -> sensor [rad]
  double mass_kg = 1.167;             ///< mass beyond the sensor before the grasp [kg] (11.45 N)
  Vec3 com_sensor_m{0.0, 0.0, 0.06};  ///< its centre of mass in the sensor frame [m]
  WrenchFrame raw_wrench_frame = WrenchFrame::kSensor;  ///< frame of ft_raw_wrench
};

/// Wrench conditioning: filtering, tare, tool compensation.
struct ConditioningParams {
  double filter_cutoff_Hz = 10.0;      ///< 2nd-order Butterworth on force, torque and acceleration
  double tare_window_s = 0.5;          ///< still window averaged for the tare [s]
  double still_speed_m_per_s = 0.005;  ///< TCP speed below which the arm counts as still
  AccelerationSource acceleration_source = AccelerationSource::kAccelerometer;
  Vec3 gravity_base_m_per_s2{0.0, 0.0, -9.81};  ///< gravity in the base frame
  /// In the free-space segments that end above a contact (approach, pre-place), f + m_hat s
  /// (zero without contact; m_hat = 0 before the grasp) is averaged with this time constant and
  /// removed as force drift for the fine segment that follows (descend, place), so that drift
  /// does not offset it by drift / K [s]; 0: off.
  double drift_tracking_time_constant_s = 0.5;
};

enum class MassMethod {
  kZAxis,         ///< eq. 8 on the vertical axis, averaged over the window
  kLeastSquares,  ///< m = -sum f.s / sum |s|^2 over all axes (s = a - g)
};

/// Mass estimation (eq. 8) and transport compensation (eq. 9).
struct MassParams {
  MassMethod method = MassMethod::kLeastSquares;
  double delay_s = 0.4;                      ///< wait after the grasp before the window opens [s]
  double window_s = 0.5;                     ///< length of the mass window [s]
  double min_specific_force_m_per_s2 = 2.0;  ///< samples with smaller |a - g| (or |s_z|) skipped
  bool compensation = true;                  ///< feed F_exc = m_hat (a - g) into the admittance
  double compensation_ramp_s = 0.2;          ///< F_exc ramps in over this time after the lock [s]
  /// At the CoM lock, the mass measured again from the CoM window's horizontal excitation (the
  /// force's response to the specific force's changes, which no constant drift since the tare
  /// reaches) and combined with the lift's by their variances; false: the lift's mass only.
  bool motion_refine = false;
};

/// What the controller assumes of its force/torque sensor, for the uncertainty it reports: take
/// the numbers from the datasheet or measure them (`wabench sensor-noise` on a still stretch of a
/// trace). Defaults: a UR5e's built-in wrist sensor as measured.
struct SensorNoiseParams {
  double force_noise_std_N = 0.1;             ///< white force noise per sample and axis [N]
  double torque_noise_std_Nm = 0.005;         ///< white torque noise per sample and axis [N m]
  double force_drift_N_per_sqrt_s = 0.1;      ///< force bias random walk [N/sqrt(s)]
  double torque_drift_Nm_per_sqrt_s = 0.002;  ///< torque bias random walk [N m/sqrt(s)]
  /// White noise of the tool accelerometer per sample and axis [m/s^2]: with mass.motion_refine
  /// it reaches the mass through the tool's and the payload's inertial force. No published UR
  /// figure: the level of the harness's ur5e preset.
  double accel_noise_std_m_per_s2 = 0.05;
  /// The tare windows' measurement raises these where the sensor is noisier (controller/
  /// sensor_check.hpp); false: the uncertainty uses the values above only (the warning
  /// sensor_noisier_than_configured is raised either way).
  bool use_measured = true;
};

enum class ComEstimateSource { kBatch, kFiltered };

/// What the CoM fit does with a torque bias constant over its window.
enum class ComTorqueBias {
  /// Left in the fit; its prior std widens the covariance (the calibrated model's term).
  kCovariance,
  /// Estimated with r under its prior (drift since the tare, tare error, the mass error's
  /// torque): an excitation in two horizontal directions then measures r free of it.
  kEstimated,
};

/// The shape of the CoM window's horizontal excitation.
enum class ExcitationPattern {
  kLine,    ///< along excitation_direction_base
  kCircle,  ///< along it and, a quarter period later, across it: both horizontal axes excited
};

/// How the CoM estimate's uncertainty (and so its rank decision) is computed.
enum class ComUncertainty {
  /// White noise with the filter's correlation, the sensor drift since the last tare and the
  /// mass estimate's error (from controller.sensor).
  kCalibrated,
  /// The paper's: white torque noise only (com.torque_noise_floor_Nm or the residual, whichever is
  /// larger), the window's samples taken as independent.
  kWhiteNoise,
};

/// CoM-offset estimation (eqs. 14-16).
struct ComParams {
  double delay_s = 0.3;      ///< wait after the compensation ramp [s]
  double window_s = 1.5;     ///< length of the CoM window [s]
  double min_force_N = 2.0;  ///< samples with a smaller payload force are skipped
  double max_std_m = 0.002;  ///< a direction is observable if its std is below this [m]
  ComUncertainty uncertainty = ComUncertainty::kCalibrated;
  double torque_noise_floor_Nm = 0.005;  ///< per-sample torque noise of the white_noise model
  double filter_time_constant_s = 0.3;   ///< first-order filter of the per-sample estimate [s]
  ComEstimateSource placement_source = ComEstimateSource::kBatch;  ///< estimate used by eq. 17
  /// Take the window's mean of f + m_hat s (zero for a rigid payload in translation) as force
  /// drift since the tare: removed from the window's forces, from the torque's lever term and,
  /// after the window, from the force. Off: the paper's plain eqs. 15-16.
  bool remove_force_drift = true;
  /// With remove_force_drift: the force's own error within the window (the drift about its mean
  /// and the noise, measured as the scatter of f + m s) taken out of the fit's normal equations
  /// (remove_force_error, controller/com_estimator.hpp). The torque fit takes the measured force
  /// as its regressor, so that error shrinks r by about its variance over the excitation force's:
  /// 0.5 mm of r_x = -85 mm for 0.4 kg over a 1.5 s window, growing with the window. Off: the
  /// error stays in (the fit before this key).
  bool remove_force_error = false;
  /// A designed horizontal excitation over the CoM window, fed forward into the commanded
  /// velocity (the admittance would filter a moving reference away): the tool accelerates by
  /// excitation_accel_m_per_s2 sin(2 pi f t), tapered in and out over the window, along
  /// excitation_direction_base (horizontal). Gravity alone leaves r along it unobservable
  /// (eqs. 14-16 rank 2); a horizontal specific force makes the system rank 3, so r_z is
  /// measured at the lock. 0: off, the paper's window (then slip.creep_check transport) [m/s^2].
  double excitation_accel_m_per_s2 = 3.0;
  double excitation_frequency_Hz = 2.0;           ///< [Hz]
  Vec3 excitation_direction_base{1.0, 0.0, 0.0};  ///< normalized where used
  ExcitationPattern excitation_pattern = ExcitationPattern::kLine;
  /// com.uncertainty calibrated only (white_noise keeps the paper's plain fit).
  ComTorqueBias torque_bias = ComTorqueBias::kCovariance;
  /// > 0: the window ends when it knows enough. Its first half (window_s / 2, the excitation's
  /// taper rising) is followed by a hold at full excitation, checked once per excitation period
  /// (or every window_s / 2 without one): when the reported horizontal std (the larger of x and
  /// y) is at most target_std_m, stopped falling (above 0.99 of the last check's) or the window
  /// would pass max_window_s, the taper's second half ends it. 0: the fixed window_s [m].
  double target_std_m = 0.0;
  double max_window_s = 4.0;  ///< the cap of a target_std_m window [s]
};

/// What the controller does once it sees the payload turning in the grasp.
enum class SlipHandling {
  kNone,   ///< report it (warning payload_slipping), place as estimated
  kLevel,  ///< turn the tool back by the estimated tilt before the place; eq. 17 from the levelled
           ///< r
};

/// What creep is judged against.
enum class CreepCheck {
  /// r_z from the first creep_window_s of pre_place against slip.com_height_m, a grasped height
  /// the user states (unset: creep is not judged).
  kTransport,
  /// r_z's change from the CoM window to an excited window held above the pre-place point, both
  /// under controller.com's excitation: no prior, the payload's own r_z at the lock is the
  /// reference.
  kExcited,
};

/// Slip in the grasp, seen from the wrist wrench alone (beyond the paper: detection off gives the
/// paper's controller).
struct SlipParams {
  bool detection = true;
  /// Gross slip: the payload's force f + m_hat s (zero for a rigid payload), low-passed, leaving
  /// its slow drift by more than this share of m_hat |g| (and more than gross_residual_floor_N
  /// and 5 sigma of the filtered force noise, as controller.sensor states it or as the last tare
  /// window measured it) is a payload_slipping fault;
  /// checked from lift-off (at the mass lock, over the recorded window) until the transport towards
  /// the support begins.
  double gross_residual_share = 0.06;
  double gross_residual_floor_N = 0.3;      ///< [N]
  double residual_time_constant_s = 0.025;  ///< low-pass of f + m_hat s [s]
  double drift_time_constant_s = 1.0;       ///< its slow drift, followed after the mass lock [s]
  CreepCheck creep_check = CreepCheck::kExcited;
  /// Creep (creep_check transport): r_z from the horizontal accelerations of the first
  /// creep_window_s of pre_place ...
  double creep_window_s = 0.4;
  /// ... below com_height_m by more than creep_sigma of its std: the payload has turned about
  /// the grasp (its CoM sank). com_height_m is r_z of the payload as grasped, which the wrench
  /// cannot tell from a turn: set it where the grasp is known (0: a box grasped at the height of
  /// its CoM); unset, r_z is estimated and traced but creep is not judged [m].
  double creep_sigma = 2.33;
  std::optional<double> com_height_m;
  /// r_z's error beyond what the fit's residual shows (the sensor's noise and drift, which the
  /// short window cannot tell from the signal), as measured with a sticking grasp and the
  /// sensor in use [m].
  double r_z_model_std_m = 0.003;
  /// Creep (creep_check excited): check_height_m above the corrected pre-place point (clear of
  /// the support for a payload that turned) the arm holds check_delay_s, then repeats the CoM
  /// window's excitation over check_window_s; r_z's change since the lock below -creep_sigma of
  /// its std (both fits' white noise and r_z_change_model_std_m), implying a tilt above
  /// level_tolerance_deg, is creep. Either check judges only a CoM far enough from the grasp
  /// axis that a turn of gross_tilt_deg would sink it past the threshold.
  double check_height_m = 0.05;         ///< [m]
  double check_delay_s = 0.3;           ///< [s]
  double check_window_s = 1.5;          ///< [s]
  double r_z_change_model_std_m = 0.0;  ///< [m]
  /// A tilt estimated above this is gross slip: the payload_slipping fault [deg].
  double gross_tilt_deg = 20.0;
  SlipHandling handling = SlipHandling::kLevel;
  double level_tolerance_deg = 0.3;  ///< the place begins once the tool is this close to level
};

/// Placement correction (eq. 17) and stacking (eq. 18).
struct PlacementParams {
  bool correction = true;          ///< apply eq. 17; off gives the nominal placement
  int layers = 1;                  ///< objects stacked on the support, n = 0 .. layers-1
  double layer_height_m = 0.04;    ///< h of eq. 18 [m]
  double max_correction_m = 0.15;  ///< horizontal correction larger than this is clamped [m]
};

/// The paper's waypoints in the base frame [m] (its waypoint k is index k-1 here).
struct Waypoints {
  Vec3 start_m{-0.10, 0.350, 0.300};
  Vec3 approach_m{0.000, 0.685, 0.050};
  Vec3 grasp_m{0.000, 0.680, -0.013};
  Vec3 measurement_m{0.133, 0.492, 0.2446};
  Vec3 pre_place_m{-0.30, 0.300, 0.030};
  Vec3 place_m{-0.30, 0.300, 0.020};
  Vec3 retreat_m{0.000, 0.400, 0.300};
};

/// How the grip force is chosen.
enum class GripRule {
  kFixed,  ///< grip_force_N throughout (the paper's)
  /// A staged lift: the payload lifted just clear of the support (lift_clear_m) and held, its
  /// weight W and horizontal torque about the TCP tau_h measured (load_window_s), then the force
  /// whose friction holds margin x (1 + a_max / g) x that load on two pads: F = margin (1 +
  /// a_max / g) sqrt(W^2 + (tau_h / pad_radius_m)^2) / (2 pad_friction), a_max the admittance's
  /// acceleration limit; never below grip_force_N, raised again at the CoM lock if m_hat and
  /// r_hat ask for more. Above max_grip_force_N the payload is set back down where it was picked
  /// and the task ends (warning grip_insufficient).
  kMeasuredLoad,
};

/// Gripper commands.
struct GripperParams {
  double grip_force_N = 100.0;        ///< the closing force [N] (10-125 N for a 2F-140)
  double finger_speed_m_per_s = 0.1;  ///< up to 0.25 m/s
  double grasp_timeout_s = 3.0;       ///< no object detected by then: fault [s]
  double grasp_settle_s = 0.5;        ///< wait after the fingers stop [s]
  double release_timeout_s = 3.0;     ///< fingers not open by then: fault [s]
  double release_settle_s = 0.3;      ///< wait after the fingers open [s]
  GripRule grip_rule = GripRule::kMeasuredLoad;
  double max_grip_force_N = 125.0;  ///< the gripper's largest force (a 2F-140's: 125 N) [N]
  /// Pad-object friction coefficient the rule assumes: state the lowest the objects may have.
  double pad_friction = 0.8;
  /// Mean radius of a pad's contact for the torque it holds, mu N rho: 11.7 mm for a 2F-140's
  /// 38 x 22 mm pad face [m].
  double pad_radius_m = 0.0117;
  double grip_margin = 1.05;     ///< friction capacity over the peak load the rule asks for
  double lift_clear_m = 0.01;    ///< the staged lift's height above the grasp point [m]
  double load_window_s = 0.3;    ///< the staged lift's load window, once still there [s]
  double regrip_settle_s = 0.2;  ///< wait after a raised force is commanded [s]
};

/// The task sequence.
struct TaskParams {
  Waypoints waypoints;
  double via_tolerance_m = 0.005;       ///< reach tolerance of via points [m] (paper 3-7.5 mm)
  double fine_tolerance_m = 0.001;      ///< reach tolerance at grasp and place [m]
  double settle_speed_m_per_s = 0.001;  ///< a segment also ends when the virtual state has
  double settle_time_s = 0.5;           ///<   been slower than this for this long, or moved
                                        ///<   less than speed x time over one such window
  double segment_timeout_s = 20.0;      ///< a segment lasting longer is a fault [s]
  double retreat_lift_m = 0.05;         ///< vertical lift after the release, before retreating
  double payload_lost_fraction = 0.5;   ///< payload force below this share of m g: dropped
  bool release_on_contact = true;       ///< release where a support stops the payload early
  double contact_force_N = 3.0;         ///<   upward force beyond the payload's weight and
  double contact_time_s = 0.02;         ///<   inertia for this long counts as support contact
};

/// The one control period: a UR e-series controller streams RTDE and executes speedl at 500 Hz
/// [s]. The default of safety.nominal_period_s (which a config may change); the virtual UR5e's
/// servo cycle, the world's control period and the simulated sensor's sample period follow it.
inline constexpr double kControlPeriod_s = 0.002;

/// Safety limits checked every step.
struct SafetyParams {
  double nominal_period_s = kControlPeriod_s;  ///< control period the filters are designed for [s]
  double max_period_s = 0.02;                  ///< a dt above this (or <= 0) is a fault [s]
  double max_external_force_N = 45.0;          ///< |F_adm| above this is a fault [N]
  double tracking_gain_per_s = 2.0;            ///< TCP-to-virtual-state position feedback [1/s]
  double speedl_accel_m_per_s2 = 4.0;          ///< acceleration handed to speedl [m/s^2]
};

struct ControllerParams {
  AdmittanceParams admittance;
  OrientationParams orientation;
  ToolParams tool;
  ConditioningParams conditioning;
  SensorNoiseParams sensor;
  MassParams mass;
  ComParams com;
  SlipParams slip;
  PlacementParams placement;
  GripperParams gripper;
  TaskParams task;
  SafetyParams safety;

  /// Throws std::invalid_argument naming the first bad field (e.g.
  /// "controller.admittance.mass_kg[2]"): each field's rule, then the checks relating fields.
  void validate() const;
};

// ---- field lists (found by ADL from the struct types) -----------------------------------------

template <typename V>
void visit(V& v, AdmittanceParams& p) {
  v("mass_kg", p.mass_kg, fields::kPositive);
  v("stiffness_N_per_m", p.stiffness_N_per_m, fields::kPositive);
  v("damping_ratio", p.damping_ratio, fields::kPositive);
  v("damping_N_s_per_m", p.damping_N_s_per_m, fields::kPositive);
  v("max_speed_m_per_s", p.max_speed_m_per_s, fields::kPositive);
  v("max_accel_m_per_s2", p.max_accel_m_per_s2, fields::kPositive);
}
template <typename V>
void visit(V& v, OrientationParams& p) {
  v("gain_per_s", p.gain_per_s, fields::kPositive);
  v("max_angular_speed_rad_per_s", p.max_angular_speed_rad_per_s, fields::kPositive);
}
template <typename V>
void visit(V& v, ToolParams& p) {
  v("tcp_offset_m", p.tcp_offset_m);
  v("tcp_rotvec_rad", p.tcp_rotvec_rad);
  v("sensor_offset_m", p.sensor_offset_m);
  v("sensor_rotvec_rad", p.sensor_rotvec_rad);
  v("mass_kg", p.mass_kg, fields::kNonNegative);
  v("com_sensor_m", p.com_sensor_m);
  v("raw_wrench_frame", p.raw_wrench_frame);
}
template <typename V>
void visit(V& v, ConditioningParams& p) {
  // Upper bound: 0.45 x Nyquist of safety.nominal_period_s, checked in validate().
  v("filter_cutoff_Hz", p.filter_cutoff_Hz, fields::kPositive);
  v("tare_window_s", p.tare_window_s, fields::kPositive);
  v("still_speed_m_per_s", p.still_speed_m_per_s, fields::kPositive);
  v("acceleration_source", p.acceleration_source);
  v("gravity_base_m_per_s2", p.gravity_base_m_per_s2);
  v("drift_tracking_time_constant_s", p.drift_tracking_time_constant_s, fields::kNonNegative);
}
template <typename V>
void visit(V& v, SensorNoiseParams& p) {
  v("force_noise_std_N", p.force_noise_std_N, fields::kNonNegative);
  v("torque_noise_std_Nm", p.torque_noise_std_Nm, fields::kNonNegative);
  v("force_drift_N_per_sqrt_s", p.force_drift_N_per_sqrt_s, fields::kNonNegative);
  v("torque_drift_Nm_per_sqrt_s", p.torque_drift_Nm_per_sqrt_s, fields::kNonNegative);
  v("accel_noise_std_m_per_s2", p.accel_noise_std_m_per_s2, fields::kNonNegative);
  v("use_measured", p.use_measured);
}
template <typename V>
void visit(V& v, MassParams& p) {
  v("method", p.method);
  v("delay_s", p.delay_s, fields::kNonNegative);
  v("window_s", p.window_s, fields::kPositive);
  v("min_specific_force_m_per_s2", p.min_specific_force_m_per_s2, fields::kPositive);
  v("compensation", p.compensation);
  v("compensation_ramp_s", p.compensation_ramp_s, fields::kNonNegative);
  v("motion_refine", p.motion_refine);
}
template <typename V>
void visit(V& v, ComParams& p) {
  v("delay_s", p.delay_s, fields::kNonNegative);
  v("window_s", p.window_s, fields::kPositive);
  v("min_force_N", p.min_force_N, fields::kNonNegative);
  v("max_std_m", p.max_std_m, fields::kPositive);
  v("uncertainty", p.uncertainty);
  v("torque_noise_floor_Nm", p.torque_noise_floor_Nm, fields::kPositive);
  v("filter_time_constant_s", p.filter_time_constant_s, fields::kPositive);
  v("placement_source", p.placement_source);
  v("remove_force_drift", p.remove_force_drift);
  v("remove_force_error", p.remove_force_error);
  v("excitation_accel_m_per_s2", p.excitation_accel_m_per_s2, fields::kNonNegative);
  v("excitation_frequency_Hz", p.excitation_frequency_Hz, fields::kPositive);
  v("excitation_direction_base", p.excitation_direction_base);
  v("excitation_pattern", p.excitation_pattern);
  v("torque_bias", p.torque_bias);
  v("target_std_m", p.target_std_m, fields::kNonNegative);
  v("max_window_s", p.max_window_s, fields::kPositive);
}
template <typename V>
void visit(V& v, SlipParams& p) {
  v("detection", p.detection);
  v("gross_residual_share", p.gross_residual_share, fields::kPositive);
  v("gross_residual_floor_N", p.gross_residual_floor_N, fields::kPositive);
  v("residual_time_constant_s", p.residual_time_constant_s, fields::kPositive);
  v("drift_time_constant_s", p.drift_time_constant_s, fields::kPositive);
  v("creep_check", p.creep_check);
  v("creep_window_s", p.creep_window_s, fields::kPositive);
  v("creep_sigma", p.creep_sigma, fields::kPositive);
  v("com_height_m", p.com_height_m, fields::kFinite);
  v("r_z_model_std_m", p.r_z_model_std_m, fields::kNonNegative);
  v("check_height_m", p.check_height_m, fields::kNonNegative);
  v("check_delay_s", p.check_delay_s, fields::kNonNegative);
  v("check_window_s", p.check_window_s, fields::kPositive);
  v("r_z_change_model_std_m", p.r_z_change_model_std_m, fields::kNonNegative);
  v("gross_tilt_deg", p.gross_tilt_deg, fields::above_up_to(0.0, 90.0, "an angle in (0, 90] deg"));
  v("handling", p.handling);
  v("level_tolerance_deg", p.level_tolerance_deg, fields::kPositive);
}
template <typename V>
void visit(V& v, PlacementParams& p) {
  v("correction", p.correction);
  v("layers", p.layers, fields::range(1, 100, "an integer in [1, 100]"));
  v("layer_height_m", p.layer_height_m, fields::kNonNegative);
  v("max_correction_m", p.max_correction_m, fields::kNonNegative);
}
template <typename V>
void visit(V& v, Waypoints& p) {
  v("start_m", p.start_m);
  v("approach_m", p.approach_m);
  v("grasp_m", p.grasp_m);
  v("measurement_m", p.measurement_m);
  v("pre_place_m", p.pre_place_m);
  v("place_m", p.place_m);
  v("retreat_m", p.retreat_m);
}
template <typename V>
void visit(V& v, GripperParams& p) {
  // Upper bound: max_grip_force_N, checked in validate().
  v("grip_force_N", p.grip_force_N, fields::range(10.0, 125.0, "10-125 N (2F-140 range)"));
  v("finger_speed_m_per_s", p.finger_speed_m_per_s, fields::range(1e-3, 0.25, "0.001-0.25 m/s"));
  v("grasp_timeout_s", p.grasp_timeout_s, fields::kPositive);
  v("grasp_settle_s", p.grasp_settle_s, fields::kNonNegative);
  v("release_timeout_s", p.release_timeout_s, fields::kPositive);
  v("release_settle_s", p.release_settle_s, fields::kNonNegative);
  v("grip_rule", p.grip_rule);
  v("max_grip_force_N", p.max_grip_force_N, fields::range(10.0, 125.0, "10-125 N (2F-140 range)"));
  v("pad_friction", p.pad_friction, fields::above_up_to(0.0, 10.0, "a coefficient in (0, 10]"));
  v("pad_radius_m", p.pad_radius_m, fields::kPositive);
  v("grip_margin", p.grip_margin, fields::range(1.0, 10.0, "a ratio in [1, 10]"));
  v("lift_clear_m", p.lift_clear_m, fields::kPositive);
  v("load_window_s", p.load_window_s, fields::kPositive);
  v("regrip_settle_s", p.regrip_settle_s, fields::kNonNegative);
}
template <typename V>
void visit(V& v, TaskParams& p) {
  v("waypoints", p.waypoints);
  v("via_tolerance_m", p.via_tolerance_m, fields::kPositive);
  v("fine_tolerance_m", p.fine_tolerance_m, fields::kPositive);
  v("settle_speed_m_per_s", p.settle_speed_m_per_s, fields::kPositive);
  v("settle_time_s", p.settle_time_s, fields::kPositive);
  v("segment_timeout_s", p.segment_timeout_s, fields::kPositive);
  v("retreat_lift_m", p.retreat_lift_m, fields::kNonNegative);
  v("payload_lost_fraction", p.payload_lost_fraction, fields::range(0.0, 1.0, "a share in [0, 1]"));
  v("release_on_contact", p.release_on_contact);
  v("contact_force_N", p.contact_force_N, fields::kPositive);
  v("contact_time_s", p.contact_time_s, fields::kNonNegative);
}
template <typename V>
void visit(V& v, SafetyParams& p) {
  v("nominal_period_s", p.nominal_period_s, fields::kPositive);
  // Lower bound: above nominal_period_s, checked in validate().
  v("max_period_s", p.max_period_s, fields::kPositive);
  v("max_external_force_N", p.max_external_force_N, fields::kPositive);
  v("tracking_gain_per_s", p.tracking_gain_per_s, fields::kNonNegative);
  v("speedl_accel_m_per_s2", p.speedl_accel_m_per_s2, fields::kPositive);
}
template <typename V>
void visit(V& v, ControllerParams& p) {
  v("admittance", p.admittance);
  v("orientation", p.orientation);
  v("tool", p.tool);
  v("conditioning", p.conditioning);
  v("sensor", p.sensor);
  v("mass", p.mass);
  v("com", p.com);
  v("slip", p.slip);
  v("placement", p.placement);
  v("gripper", p.gripper);
  v("task", p.task);
  v("safety", p.safety);
}

inline const std::array<fields::EnumName<AccelerationSource>, 2>& enum_table(AccelerationSource) {
  static const std::array<fields::EnumName<AccelerationSource>, 2> t{
      {{AccelerationSource::kAccelerometer, "accelerometer"},
       {AccelerationSource::kTcpSpeedDerivative, "tcp_speed_derivative"}}};
  return t;
}
inline const std::array<fields::EnumName<WrenchFrame>, 2>& enum_table(WrenchFrame) {
  static const std::array<fields::EnumName<WrenchFrame>, 2> t{
      {{WrenchFrame::kSensor, "sensor"}, {WrenchFrame::kBase, "base"}}};
  return t;
}
inline const std::array<fields::EnumName<MassMethod>, 2>& enum_table(MassMethod) {
  static const std::array<fields::EnumName<MassMethod>, 2> t{
      {{MassMethod::kZAxis, "z_axis"}, {MassMethod::kLeastSquares, "least_squares"}}};
  return t;
}
inline const std::array<fields::EnumName<ComUncertainty>, 2>& enum_table(ComUncertainty) {
  static const std::array<fields::EnumName<ComUncertainty>, 2> t{
      {{ComUncertainty::kCalibrated, "calibrated"}, {ComUncertainty::kWhiteNoise, "white_noise"}}};
  return t;
}
inline const std::array<fields::EnumName<ComTorqueBias>, 2>& enum_table(ComTorqueBias) {
  static const std::array<fields::EnumName<ComTorqueBias>, 2> t{
      {{ComTorqueBias::kCovariance, "covariance"}, {ComTorqueBias::kEstimated, "estimated"}}};
  return t;
}
inline const std::array<fields::EnumName<ExcitationPattern>, 2>& enum_table(ExcitationPattern) {
  static const std::array<fields::EnumName<ExcitationPattern>, 2> t{
      {{ExcitationPattern::kLine, "line"}, {ExcitationPattern::kCircle, "circle"}}};
  return t;
}
inline const std::array<fields::EnumName<CreepCheck>, 2>& enum_table(CreepCheck) {
  static const std::array<fields::EnumName<CreepCheck>, 2> t{
      {{CreepCheck::kTransport, "transport"}, {CreepCheck::kExcited, "excited"}}};
  return t;
}
inline const std::array<fields::EnumName<SlipHandling>, 2>& enum_table(SlipHandling) {
  static const std::array<fields::EnumName<SlipHandling>, 2> t{
      {{SlipHandling::kNone, "none"}, {SlipHandling::kLevel, "level"}}};
  return t;
}
inline const std::array<fields::EnumName<GripRule>, 2>& enum_table(GripRule) {
  static const std::array<fields::EnumName<GripRule>, 2> t{
      {{GripRule::kFixed, "fixed"}, {GripRule::kMeasuredLoad, "measured_load"}}};
  return t;
}
inline const std::array<fields::EnumName<ComEstimateSource>, 2>& enum_table(ComEstimateSource) {
  static const std::array<fields::EnumName<ComEstimateSource>, 2> t{
      {{ComEstimateSource::kBatch, "batch"}, {ComEstimateSource::kFiltered, "filtered"}}};
  return t;
}

}  // namespace wabench::controller
