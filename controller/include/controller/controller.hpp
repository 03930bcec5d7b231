#pragma once
/// The wrench-aware admittance controller: one step() per control cycle.
///
/// Inputs are what a UR5e's RTDE interface gives, in its units and frames; outputs are what a
/// runner can send (a speedl twist, its acceleration, a gripper command) plus diagnostics.
/// Construction validates the parameters (throws std::invalid_argument naming the field);
/// step() never allocates and never throws.

#include <cstdint>
#include <string>

#include "controller/admittance.hpp"
#include "controller/com_estimator.hpp"
#include "controller/diagnostics.hpp"
#include "controller/grip.hpp"
#include "controller/mass_estimator.hpp"
#include "controller/math.hpp"
#include "controller/params.hpp"
#include "controller/phases.hpp"
#include "controller/placement.hpp"
#include "controller/sensor_check.hpp"
#include "controller/slip_monitor.hpp"
#include "controller/wrench_conditioning.hpp"

namespace wabench::controller {

/// Fault bits: any of them stops the arm (zero twist) until reset().
namespace fault {
constexpr std::uint32_t kNonFiniteInput = 1u << 0;  ///< NaN or inf anywhere in the input
constexpr std::uint32_t kBadPeriod = 1u << 1;       ///< dt not k control periods (period_count)
constexpr std::uint32_t kForceLimit = 1u << 2;      ///< |F_adm| above max_external_force_N
constexpr std::uint32_t kSegmentTimeout = 1u << 3;  ///< a phase lasted longer than allowed
constexpr std::uint32_t kGraspFailed = 1u << 4;     ///< no object detected in time
constexpr std::uint32_t kReleaseFailed = 1u << 5;   ///< fingers did not open in time
constexpr std::uint32_t kPayloadLost = 1u << 6;     ///< payload force vanished in transport
constexpr std::uint32_t kMassInvalid = 1u << 7;     ///< no usable mass sample, or mass <= 0
/// Gross slip: the payload moved in the grasp (slip.gross_residual_share, slip.gross_tilt_deg).
constexpr std::uint32_t kPayloadSlipping = 1u << 8;
}  // namespace fault

/// Warning bits: reported, the task goes on.
namespace warning {
constexpr std::uint32_t kComUnobservable = 1u << 0;  ///< a horizontal CoM direction not observable
constexpr std::uint32_t kCorrectionClamped = 1u << 1;        ///< eq. 17 correction clamped
constexpr std::uint32_t kSettledOutsideTolerance = 1u << 2;  ///< a segment ended by settling
constexpr std::uint32_t kSpeedLimited = 1u << 3;             ///< the admittance hit a limit
constexpr std::uint32_t kReleasedOnContact = 1u << 4;  ///< released where a support stopped it
/// The CoM estimate eq. 17 uses has a horizontal std above com.max_std_m (e.g. a mass error's
/// share), though its directions count as observable.
constexpr std::uint32_t kComPoorlyObserved = 1u << 5;
/// The payload turned in the grasp (creep): its CoM sank (slip.creep_sigma).
constexpr std::uint32_t kPayloadSlipping = 1u << 6;
/// A tare window measured the sensor's white noise or drift above controller.sensor, beyond its
/// sampling spread (diagnostics sensor.exceeded names the components; controller/sensor_check.hpp).
constexpr std::uint32_t kSensorNoisierThanConfigured = 1u << 7;
/// The load needs more grip force than gripper.max_grip_force_N, or moved in the grasp as the
/// staged lift took its weight (with payload_slipping): set back down where it was picked, and
/// the task ended there (gripper.grip_rule measured_load).
constexpr std::uint32_t kGripInsufficient = 1u << 8;
}  // namespace warning

/// "non_finite_input|force_limit" etc.; allocates, for logs and reports only.
std::string describe_faults(std::uint32_t faults);
std::string describe_warnings(std::uint32_t warnings);

struct GripperState {
  double width_m = 0.0;          ///< finger opening [m]
  bool moving = false;           ///< fingers in motion
  bool object_detected = false;  ///< fingers stopped on an object
};

/// One cycle of RTDE outputs.
struct ControllerInput {
  double timestamp_s = 0.0;            ///< controller time [s]
  Vec6 q_rad = Vec6::Zero();           ///< actual_q
  Vec6 qd_rad_per_s = Vec6::Zero();    ///< actual_qd
  Vec6 tcp_pose_base = Vec6::Zero();   ///< actual_TCP_pose: x y z [m], rotation vector [rad]
  Vec6 tcp_speed_base = Vec6::Zero();  ///< actual_TCP_speed: v [m/s], w [rad/s]
  Vec6 ft_raw_wrench = Vec6::Zero();   ///< ft_raw_wrench [N, N m], about the sensor origin
  Vec3 tool_accelerometer_m_per_s2 = Vec3(0.0, 0.0, 9.81);  ///< specific force, sensor frame
  GripperState gripper;
};

struct GripperCommand {
  bool close = false;          ///< desired state: closed on the object
  double force_N = 0.0;        ///< grip force
  double speed_m_per_s = 0.0;  ///< finger speed
};

struct ControllerOutput {
  Vec6 twist_base = Vec6::Zero();  ///< speedl xd: v [m/s], w [rad/s], base frame
  double accel_m_per_s2 = 0.0;     ///< speedl a
  GripperCommand gripper;
  ControllerDiagnostics diag;  ///< controller/diagnostics.hpp
};

enum class StepStatus { kOk, kDone, kFault };

/// Relative tolerance on a step's dt: within 1 % of a whole number of periods.
inline constexpr double kPeriodTolerance = 0.01;

/// Control periods a step of dt [s] spans: k when |dt - k P| <= 1 % of P for an integer k with
/// 1 <= k <= safety.max_period_s / P (P = safety.nominal_period_s); 0 for any other dt (a bad
/// period: non-finite, <= 0, jittered by more than 1 %, or too long). k - 1 cycles were missed.
int period_count(double dt, const SafetyParams& safety);

/// No NaN or inf anywhere in the input (else the kNonFiniteInput fault).
bool input_is_finite(const ControllerInput& in);

/// The CoM window's circle excitation velocity at t [s]: (a / w) taper^2 (sin(w t) along -
/// cos(w t) across), a [m/s^2] the acceleration's magnitude, w [rad/s] its angular frequency.
Vec3 circle_excitation_velocity(double accel_m_per_s2, double w_rad_per_s, double t, double taper,
                                const Vec3& along, const Vec3& across);

/// What a control loop drives, one step() per cycle: the task (WrenchAwareController) or the
/// tool's identification (ToolIdentifier, controller/tool_identification.hpp).
class CycleController {
 public:
  virtual ~CycleController() = default;
  /// Back to the first stage; the next step() takes its pose as the start.
  virtual void reset() = 0;
  /// One control cycle, dt [s] after the previous one. Never allocates or throws.
  virtual StepStatus step(const ControllerInput& in, double dt, ControllerOutput& out) = 0;
};

/// The wrench-aware admittance controller of the paper (eqs. 1-18).
class WrenchAwareController final : public CycleController {
 public:
  /// Validates params (throws std::invalid_argument naming the field).
  explicit WrenchAwareController(const ControllerParams& params);

  /// Back to the first phase; the next step() takes its pose as the start.
  void reset() override;

  /// One control cycle, dt [s] after the previous one: k = period_count(dt) periods of the fixed
  /// period (safety.nominal_period_s) on every timer and k steps of the admittance's one
  /// discretization; k = 0 is the kBadPeriod fault. Never allocates or throws.
  StepStatus step(const ControllerInput& in, double dt, ControllerOutput& out) override;

  const ControllerParams& params() const { return params_; }
  Phase phase() const { return phase_; }

 private:
  void start(const ControllerInput& in);
  void enter(Phase phase);
  bool reached_reference();
  bool reached(double tolerance_m);
  bool support_contact(const Vec3& excess_force_base, double dt);
  /// A support met (support_contact): the payload released there, warning released_on_contact.
  bool released_on_support(const Vec3& excess_force_base, double dt);
  void begin_release();
  void raise(std::uint32_t fault_bits);
  void lock_com();
  void track_free_drift(const Vec3& residual_base, double dt);
  /// Removes a force bias [N, base] from the conditioned force from now on.
  void remove_force_bias(const Vec3& bias_base);
  double payload_weight_N() const;  // m_hat |g|
  Vec3 up_unit() const;             // against gravity
  /// The payload force below task.payload_lost_fraction of m_hat |g|: the payload is gone.
  bool payload_force_vanished(const Vec3& f_base) const;
  /// What the slip monitor sees of this step.
  SlipMonitor::Sample slip_sample(const ConditionedWrench& cw, const Vec3& force_residual,
                                  double dt) const;
  /// Raises or reports what the slip monitor saw, and levels the payload when it says so;
  /// true when it stopped the task (fault).
  bool apply(const SlipMonitor::Event& e);
  void advance_task(const ControllerInput& in, double dt);
  // The phases' steps (advance_task dispatches on the phase).
  void tare_step(double tcp_speed, double dt);
  void grasp_step(const GripperState& gripper, double dt);
  void load_check_step(const ConditionedWrench& cw, const Vec3& force_residual, double dt);
  /// The grip force a load of weight W [N] and horizontal torque tau_h [N m] asks for; raises
  /// the command to it, or begins the set-down (false) when it is above the gripper's maximum.
  bool grip_for_load(double weight_N, double torque_h_Nm);
  void begin_set_down();
  void mass_window_step(const ConditionedWrench& cw, const Vec3& force_residual, double dt);
  void add_mass_sample(const ConditionedWrench& cw);  // eq. 8's running estimate
  /// Locks the mass and its uncertainty, and opens the CoM system; false: the mass_invalid fault.
  bool lock_mass();
  void com_window_step(const ConditionedWrench& cw, const Vec3& force_residual, double dt);
  void place_step(const Vec3& force_residual, double dt);
  void creep_window_step(const ConditionedWrench& cw, const Vec3& force_residual, double dt);
  double check_window_time_s() const;
  bool excited_creep_check() const {
    return params_.slip.detection && params_.slip.creep_check == CreepCheck::kExcited;
  }
  void release_step(const GripperState& gripper, double dt);
  void retreat_step();
  void check_segment(const ConditionedWrench& cw, double dt);
  void fill_output(ControllerOutput& out) const;
  /// The CoM window's designed excitation velocity now [m/s, base] (com.excitation_*).
  Vec3 excitation_velocity() const;
  Vec3 excitation_wave(double t, double taper) const;
  double excitation_angular_frequency() const;  // 2 pi com.excitation_frequency_Hz [rad/s]

  ControllerParams params_;
  AdmittanceModel admittance_;
  AdmittanceModel ideal_;
  Vec3 excitation_offset_ = Vec3::Zero();    // TCP off the admittance state by the excitation [m]
  Vec3 excitation_velocity_ = Vec3::Zero();  // the excitation commanded last step [m/s]
  WrenchConditioner conditioner_;
  MassEstimator mass_estimator_;
  ComAccumulator com_accumulator_;

  bool initialized_ = false;
  Phase phase_ = Phase::kStartupTare;
  int periods_this_step_ = 0;
  long missed_periods_ = 0;
  double time_s_ = 0.0;
  // The current segment's timers, all reset when a phase begins (enter()).
  struct Segment {
    double time_s = 0.0;                // since the phase began
    double settle_timer_s = 0.0;        // virtual speed below task.settle_speed_m_per_s
    double settle_window_s = 0.0;       // net-motion window of the settle test
    Vec3 settle_anchor = Vec3::Zero();  // virtual position at the window's start
    bool settled_by_window = false;
    double tare_still_s = 0.0;       // still for the tare window
    double fingers_settled_s = 0.0;  // fingers stopped after closing or opening
    double payload_lost_s = 0.0;     // payload force below task.payload_lost_fraction
    double contact_timer_s = 0.0;    // support force above task.contact_force_N
    double load_s = 0.0;             // in the staged lift's load window
    Vec3 load_f_sum = Vec3::Zero();  // its force and torque sums
    Vec3 load_tau_sum = Vec3::Zero();
    int load_samples = 0;
    bool load_measured = false;
    double regrip_s = 0.0;        // since the load was measured (a raised force takes hold)
    double check_start_s = -1.0;  // the creep window's hold point reached (segment time)
    bool creep_judged = false;    // the creep window's verdict taken
    // com.target_std_m: the CoM window's hold at full excitation, in whole checks.
    struct ComHold {
      double length_s = 0.0;    // decided once done
      bool done = false;        // the taper's second half has begun
      int checks = 0;           // checks taken
      double last_std_m = 0.0;  // the horizontal std at the last check
    } com_hold;
  };
  Segment segment_;
  int layer_ = 0;
  std::uint32_t faults_ = 0;
  std::uint32_t warnings_ = 0;
  Mat3 R_target_base_ = Mat3::Identity();
  Vec3 p_ref_ = Vec3::Zero();
  Vec3 p_tcp_ = Vec3::Zero();
  Vec3 f_exc_ = Vec3::Zero();
  Vec3 f_adm_ = Vec3::Zero();
  bool gripper_close_ = false;
  bool tare_running_ = false;
  GripDiagnostics grip_;        // its force_N is the grip force commanded
  Vec3 p_pick_ = Vec3::Zero();  // the TCP when the grasp settled
  bool stopping_ = false;       // set down for want of grip: the task ends after the release

  // The noise the CoM window's torques carry (com_noise_model) and the mass's share of r's error.
  ComNoiseModel com_noise_model() const;
  /// Variance of the last tare's mean from white noise of this std per sample.
  double tare_mean_var(double white_std) const;
  Mat3 com_covariance() const;
  /// com.torque_bias estimated (with the calibrated uncertainty).
  bool joint_torque_bias() const;
  struct WindowMass {
    double mass_kg;
    double std_kg;
  };
  /// The mass the CoM window's force bias is formed with (mass.motion_refine).
  WindowMass window_mass() const;
  /// Eqs. 14-16 over the CoM window's samples so far.
  ComSolution solve_window() const;
  double com_window_length_s() const;  // since the first CoM sample [s]
  double com_window_time_s() const;    // into the CoM window (its excitation's clock) [s]
  Vec3 window_force_bias(double mass_kg) const;
  /// com.remove_force_error: the force's error scatter within the window [N^2].
  Mat3 force_error_scatter(double mass_kg) const;
  /// com.target_std_m: the hold's check at t [s] into the window (after the taper's first half).
  void check_com_hold(double t);
  /// The excitation's taper at t [s] into the CoM window; negative outside it.
  double com_window_taper(double t) const;
  double com_window_end_s() const;  // its length: window_s, plus the hold
  double drift_white_equivalent_s() const;

  double filter_correlation_ = 1.0;  // filtered samples per independent one
  double tare_end_s_ = 0.0;          // when the last tare's window ended
  double tare_length_s_ = 0.0;       // and its length
  double mass_window_start_s_ = 0.0;
  double com_window_start_s_ = -1.0;  // first CoM sample; < 0: none yet

  MassEstimate mass_;
  double mass_std_kg_ = 0.0;
  bool mass_locked_ = false;
  double compensation_gain_ = 0.0;

  ComSolution com_;
  Vec3 com_sample_ = Vec3::Zero();
  Vec3 com_filtered_ = Vec3::Zero();
  bool com_filtered_primed_ = false;
  bool com_locked_ = false;
  Vec3 com_used_ = Vec3::Zero();
  Vec3 free_drift_ = Vec3::Zero();  // averaged f + m_hat s in free space (drift tracking)
  bool free_drift_primed_ = false;
  Vec3 pre_place_cmd_ = Vec3::Zero();
  Vec3 place_cmd_ = Vec3::Zero();

  // The measured orientation, and the one at the first step (held between payloads).
  Mat3 R_actual_ = Mat3::Identity();
  Mat3 R_start_base_ = Mat3::Identity();

  SlipMonitor slip_;  // after filter_correlation_, which it is built from
  SensorCheck sensor_check_;
};

}  // namespace wabench::controller
