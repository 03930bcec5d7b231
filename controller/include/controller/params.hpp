#pragma once
/// Every gain, window, threshold and waypoint of the controller, as named fields with units.
///
/// `ControllerParams::validate()` throws std::invalid_argument naming the offending field, its
/// value and what was expected; it is kept apart from the computation and is called once, at
/// construction of the controller. Defaults are the paper's later setting (M = 4 kg, K = 300 N/m,
/// damping ratio 4 on x, y, z) and its seven waypoints.

#include <optional>
#include <string>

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
};

enum class ComEstimateSource { kBatch, kFiltered };

/// CoM-offset estimation (eqs. 14-16).
struct ComParams {
  double delay_s = 0.3;                 ///< wait after the compensation ramp [s]
  double window_s = 1.5;                ///< length of the CoM window [s]
  double min_force_N = 2.0;             ///< samples with a smaller payload force are skipped
  double torque_noise_std_Nm = 0.005;   ///< per-sample torque noise floor for the rank decision
  double max_std_m = 0.002;             ///< a direction is observable if its std is below this [m]
  double filter_time_constant_s = 0.3;  ///< first-order filter of the per-sample estimate [s]
  ComEstimateSource placement_source = ComEstimateSource::kBatch;  ///< estimate used by eq. 17
  /// Take the window's mean of f + m_hat s (zero for a rigid payload in translation) as force
  /// drift since the tare: removed from the window's forces, from the torque's lever term and,
  /// after the window, from the force. Off: the paper's plain eqs. 15-16.
  bool remove_force_drift = true;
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

/// Gripper commands.
struct GripperParams {
  double grip_force_N = 100.0;        ///< 10-125 N for a 2F-140
  double finger_speed_m_per_s = 0.1;  ///< up to 0.25 m/s
  double grasp_timeout_s = 3.0;       ///< no object detected by then: fault [s]
  double grasp_settle_s = 0.5;        ///< wait after the fingers stop [s]
  double release_timeout_s = 3.0;     ///< fingers not open by then: fault [s]
  double release_settle_s = 0.3;      ///< wait after the fingers open [s]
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

/// Safety limits checked every step.
struct SafetyParams {
  double nominal_period_s = 0.002;     ///< control period the filters are designed for [s]
  double max_period_s = 0.02;          ///< a dt above this (or <= 0) is a fault [s]
  double max_external_force_N = 45.0;  ///< |F_adm| above this is a fault [N]
  double tracking_gain_per_s = 2.0;    ///< TCP-to-virtual-state position feedback [1/s]
  double speedl_accel_m_per_s2 = 4.0;  ///< acceleration handed to speedl [m/s^2]
};

struct ControllerParams {
  AdmittanceParams admittance;
  OrientationParams orientation;
  ToolParams tool;
  ConditioningParams conditioning;
  MassParams mass;
  ComParams com;
  PlacementParams placement;
  GripperParams gripper;
  TaskParams task;
  SafetyParams safety;

  /// Throws std::invalid_argument naming the first bad field (e.g. "admittance.mass_kg[2]").
  void validate() const;
};

}  // namespace wabench::controller
