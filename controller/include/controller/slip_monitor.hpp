#pragma once
/// Slip of the payload in the grasp, seen from the wrist wrench alone.
///
/// Gross slip: a rigid payload's force is f = -m s (s = a - g at the sensor), so f + m_hat s is
/// the sensor's slow force drift plus the mass error times s. A payload moving in the grasp
/// accelerates apart from the tool and leaves that residual for a tenth of a second or more by
/// a tenth of its weight or more (a payload that sticks: 2 % of its weight once lifted).
///
/// Creep: a payload turning slowly about the grasp keeps its horizontal CoM offset r_h almost
/// (r_h changes by r (1 - cos theta)) but its CoM sinks: r_z = r_z0 - |r_h| sin theta. r_z is seen
/// in the torque of horizontal accelerations, tau_h = r_z x f_h.
///
/// SlipMonitor runs both checks for the controller (controller.slip): it owns their state and
/// says, step by step, what it saw; the controller raises the fault or warning and, when told
/// to level the payload, turns its orientation target. Real-time safe: no allocation after
/// construction, no throw.

#include <vector>

#include "controller/diagnostics.hpp"
#include "controller/math.hpp"
#include "controller/params.hpp"
#include "controller/phases.hpp"

namespace wabench::controller {

/// |low-passed (f + m_hat s) - its slow drift|, two first-order filters.
class NewtonResidual {
 public:
  /// Both filters start at `drift`.
  void start(const Vec3& drift);
  /// One sample of f + m_hat s over dt [s]; returns the deviation [N].
  double update(const Vec3& residual, double dt, double fast_time_constant_s,
                double slow_time_constant_s, bool follow_drift);
  double deviation() const { return (fast_ - slow_).norm(); }
  /// Moves both filters by delta [N]: a bias removed from the force steps every later sample
  /// by -bias, which is bookkeeping, not motion, and must not read as a deviation.
  void shift(const Vec3& delta) {
    fast_ += delta;
    slow_ += delta;
  }

 private:
  Vec3 fast_ = Vec3::Zero();
  Vec3 slow_ = Vec3::Zero();
};

/// The wrench from the grasp to the mass lock, kept so that the lift can be checked with the
/// mass once it is known. Capacity fixed at construction; add() never allocates.
class LiftRecorder {
 public:
  explicit LiftRecorder(int capacity);
  void reset() { count_ = 0; }
  /// Returns false (and keeps the earlier samples) once full.
  bool add(const Vec3& f_base, const Vec3& s_base, double dt);

  struct Check {
    double max_deviation_N = 0.0;  ///< largest |low-passed residual - drift| after lift-off
    double lift_off_s = -1.0;      ///< time from the first sample to lift-off; < 0: none
    double peak_s = -1.0;          ///< time of the largest deviation, from the first sample
    Vec3 drift_N = Vec3::Zero();   ///< mean residual from settle_s after lift-off to the end
    NewtonResidual residual;       ///< the filters' state at the last sample
  };
  /// Replays the samples with mass m [kg]: lift-off is the first sample whose force along
  /// gravity_unit carries lift_share of m |g|; the check begins check_delay_s after it.
  Check check(double mass_kg, const Vec3& gravity_base, double lift_share, double check_delay_s,
              double settle_s, double fast_time_constant_s, double slow_time_constant_s) const;

 private:
  struct Sample {
    Vec3 f;
    Vec3 s;
    double dt;
  };
  std::vector<Sample> samples_;
  int count_ = 0;
};

/// One-parameter least squares of r_z from tau_x - r_y f_z = -r_z f_y + c_x and
/// tau_y + r_x f_z = r_z f_x + c_y (r_x, r_y known; c: torque offsets, one per axis).
class TiltRegression {
 public:
  void reset();
  void add(const Vec3& f_base, const Vec3& tau_tcp_base, double r_x, double r_y);

  struct Result {
    bool valid = false;
    double r_z_m = 0.0;
    double white_std_m = 0.0;   ///< from the fit's residual, the samples' correlation included
    double excitation_N = 0.0;  ///< rms horizontal force about its mean
    int samples = 0;
  };
  /// filter_correlation: filtered samples per independent one.
  Result solve(double filter_correlation) const;

 private:
  struct Row {
    double n = 0.0, g = 0.0, gg = 0.0, y = 0.0, gy = 0.0, yy = 0.0;
    void add(double gi, double yi);
    double cgg() const { return gg - g * g / n; }
    double cgy() const { return gy - g * y / n; }
    double cyy() const { return yy - y * y / n; }
  };
  Row x_;
  Row y_;
};

/// r_z with the horizontal CoM offset given only at the end: the rows of TiltRegression with
/// tau_i - k_i f_z kept apart, so that r_x, r_y (k_x = -r_y, k_y = r_x) may be known after the
/// samples (the CoM window's own lock). O(1) memory, real-time safe.
class DeferredTiltFit {
 public:
  void reset();
  void add(const Vec3& f_base, const Vec3& tau_base);
  /// As TiltRegression::solve, with the offset (r_x, r_y) of the torque's reference point.
  TiltRegression::Result solve(double r_x, double r_y, double filter_correlation) const;
  int samples() const { return static_cast<int>(x_.n); }

 private:
  // Sums of g (regressor), a (torque) and b (f_z) for y = a + k b.
  struct Row {
    double n = 0.0, g = 0.0, gg = 0.0, a = 0.0, b = 0.0, ga = 0.0, gb = 0.0, aa = 0.0, ab = 0.0,
           bb = 0.0;
    void add(double gi, double ai, double bi);
    double cgg() const { return gg - g * g / n; }
    double cgy(double k) const { return ga + k * gb - g * (a + k * b) / n; }
    double cyy(double k) const {
      const double y = a + k * b;
      return aa + 2.0 * k * ab + k * k * bb - y * y / n;
    }
  };
  Row x_;
  Row y_;
};

/// The tilt [rad] of a payload whose CoM offset r sank below its grasped height: the turn about
/// the horizontal axis normal to r's horizontal part that takes (|r_h|, h) to (|r_h|, r_z),
/// positive when the CoM sank. 0 when r has no horizontal part.
double tilt_from_com(const Vec3& r_m, double grasped_height_m, const Vec3& up_unit);

/// The axis the payload turns about when its CoM sinks: up x r_h (unit); zero without r_h.
Vec3 sinking_axis(const Vec3& r_m, const Vec3& up_unit);

/// Gross slip and creep of the payload in the grasp (controller.slip), from the lift to the end
/// of the creep window, one layer at a time.
class SlipMonitor {
 public:
  /// What one control step shows the monitor.
  struct Sample {
    Vec3 f_base = Vec3::Zero();               ///< conditioned force on the robot [N]
    Vec3 tau_tcp_base = Vec3::Zero();         ///< conditioned torque about the TCP [N m]
    Vec3 force_residual = Vec3::Zero();       ///< f + m_hat s [N]
    double mass_kg = 0.0;                     ///< m_hat [kg]
    bool mass_locked = false;                 ///< m_hat locked (the gross check needs it)
    bool payload_held = false;                ///< the payload force has not vanished
    double tare_force_noise_N = 0.0;          ///< force noise the last tare window measured [N]
    Vec3 com_used_m = Vec3::Zero();           ///< CoM estimate eq. 17 uses [m]
    Vec3 specific_force_base = Vec3::Zero();  ///< s = a - g at the payload [m/s^2]
    Vec3 lever_base = Vec3::Zero();           ///< p_tcp - p_sensor [m]
    double time_s = 0.0;                      ///< controller time [s]
    double dt = 0.0;                          ///< step length [s]
  };
  /// What a step saw.
  struct Event {
    bool slipping = false;  ///< gross slip, or a tilt above slip.gross_tilt_deg: stop (fault)
    bool creep = false;     ///< the payload turned in the grasp (warning)
    /// slip.handling level: turn the orientation target by turn_back_base (to the left of it);
    /// the levelled CoM offset eq. 17 takes is com_levelled_m.
    bool level = false;
    Mat3 turn_back_base = Mat3::Identity();
    Vec3 com_levelled_m = Vec3::Zero();
  };

  /// gravity_base [m/s^2]; filter_correlation: filtered samples per independent one;
  /// force_noise_std_N: controller.sensor's; lift_capacity: samples from the mass window's
  /// start to its lock.
  SlipMonitor(const SlipParams& params, const Vec3& gravity_base, double filter_correlation,
              double force_noise_std_N, int lift_capacity);

  /// A new payload: every check and figure back to its start.
  void reset();
  /// One step of the phase `traits` (its gross-slip and creep checks, from the phase table).
  Event update(const Sample& s, const PhaseTraits& traits);
  /// One sample of the lift (staged lift, mass window), kept for the lift's check.
  void record_lift(const Vec3& f_base, const Vec3& specific_force_base, double dt);
  /// At the mass lock: the lift replayed with the locked mass; true when the payload moved in
  /// the grasp as its weight came onto it (gross slip).
  bool lift_slipped(const Sample& s);
  /// A force bias removed from the conditioned force [N, base]: the residual's filters move
  /// with it.
  void remove_force_bias(const Vec3& bias_base) { newton_residual_.shift(-bias_base); }
  /// The orientation target is within slip.level_tolerance_deg of the actual (or no levelling).
  bool levelled(const Mat3& R_target_base, const Mat3& R_actual_base) const;
  /// The payload released: no longer levelling it.
  void end_levelling() { levelling_ = false; }

  /// slip.creep_check excited: one sample of the CoM window (its excitation) ...
  void add_lock_sample(const Sample& s);
  /// ... and the lock, with the CoM offset r_lock [m] the window gave: r_z there is creep's
  /// reference. The fit's force is -m_hat s: mass_ratio is the window's m_hat over the one the
  /// check will use (mass.motion_refine changes it at the lock), which scales the fit's r.
  void lock_reference(const Vec3& r_lock_m, const Vec3& lever_base, double mass_ratio = 1.0);
  /// One sample of the check window above the pre-place point ...
  void add_check_sample(const Sample& s);
  /// ... and its end: r_z's change since the lock judged.
  Event finish_check(const Sample& s);
  /// The lock's fit exists (creep_check excited, samples with the excitation).
  bool has_reference() const { return reference_.valid; }

  void fill(SlipDiagnostics& d) const;
  void fill(CreepDiagnostics& d) const;

 private:
  double gross_residual_limit_N(const Sample& s) const;
  Event check_creep(const Sample& s);
  /// The verdict's event for a tilt [rad] estimated from r_est against the grasped height (as
  /// tilt_deg_ already holds it): creep, gross slip, or levelling as slip.handling asks.
  Event judge_tilt(const Vec3& r_est, double tilt_rad, double time_s);
  /// A sensor-origin fit solved with the lock's r_x, r_y, its r_z moved to the TCP.
  TiltRegression::Result solve_about_tcp(const DeferredTiltFit& fit) const;
  /// Whether a turn of slip.gross_tilt_deg would sink a CoM at r by more than threshold_m.
  bool resolves_turns(const Vec3& r_m, double threshold_m) const;

  SlipParams params_;
  Vec3 gravity_base_;
  double filter_correlation_;
  double force_noise_std_N_;
  LiftRecorder lift_recorder_;
  NewtonResidual newton_residual_;
  TiltRegression tilt_regression_;
  TiltRegression::Result tilt_fit_;
  bool levelling_ = false;       // the orientation target turned to level the payload
  double creep_window_s_ = 0.0;  // time in the creep window so far
  double gross_slip_s_ = 0.0;    // residual above the gross-slip limit, payload held
  bool creep_checked_ = false;
  double residual_N_ = kNoValue;
  double residual_max_N_ = 0.0;
  double r_z_std_m_ = kNoValue;
  double tilt_deg_ = kNoValue;
  double detected_s_ = kNoValue;
  // slip.creep_check excited: the fits use the sensor-origin torque against -m_hat s, so the
  // force sensor's drift does not enter and the mass error scales both windows alike.
  DeferredTiltFit lock_fit_;
  DeferredTiltFit check_fit_;
  TiltRegression::Result reference_;  // the lock's fit, r_z about the TCP
  Vec3 lock_com_m_ = Vec3::Zero();
  Vec3 lock_lever_base_ = Vec3::Zero();
  double r_z_change_m_ = kNoValue;
  double r_z_change_std_m_ = kNoValue;
  double r_z_check_m_ = kNoValue;
};

}  // namespace wabench::controller
