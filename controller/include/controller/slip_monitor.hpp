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

#include <vector>

#include "controller/math.hpp"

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

/// The tilt [rad] of a payload whose CoM offset r sank below its grasped height: the turn about
/// the horizontal axis normal to r's horizontal part that takes (|r_h|, h) to (|r_h|, r_z),
/// positive when the CoM sank. 0 when r has no horizontal part.
double tilt_from_com(const Vec3& r_m, double grasped_height_m, const Vec3& up_unit);

/// The axis the payload turns about when its CoM sinks: up x r_h (unit); zero without r_h.
Vec3 sinking_axis(const Vec3& r_m, const Vec3& up_unit);

}  // namespace wabench::controller
