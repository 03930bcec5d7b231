// The CoM window's designed excitation (controller.com.excitation_*) and the excited creep
// check's window (controller.slip.creep_check excited), which repeats it above the pre-place
// point.
#include <cmath>

#include "controller/controller.hpp"

namespace wabench::controller {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

// Held above the pre-place point: check_delay_s to settle, then the CoM window's excitation over
// check_window_s; r_z's change since the lock judged at its end, then the place once level. A
// payload sagging onto the support on the way there (compensation off) is released there, as in
// the place segments.
void WrenchAwareController::creep_window_step(const ConditionedWrench& cw,
                                              const Vec3& force_residual, double dt) {
  const SlipParams& sp = params_.slip;
  if (released_on_support(force_residual, dt)) return;
  if (segment_.check_start_s < 0.0) {
    if (!reached(params_.task.via_tolerance_m)) return;  // the hold point, as a via point
    segment_.check_start_s = segment_.time_s;
  }
  const double t = check_window_time_s();
  if (t > 0.0 && t <= sp.check_window_s) {
    slip_.add_check_sample(slip_sample(cw, force_residual, dt));
    return;
  }
  if (t <= sp.check_window_s) return;
  if (!segment_.creep_judged) {
    segment_.creep_judged = true;
    if (apply(slip_.finish_check(slip_sample(cw, force_residual, dt)))) return;
  }
  if (slip_.levelled(R_target_base_, R_actual_)) enter(Phase::kPrePlace);
}

// Time into the check window's excitation: the hold point reached, check_delay_s waited.
double WrenchAwareController::check_window_time_s() const {
  return segment_.time_s - segment_.check_start_s - params_.slip.check_delay_s;
}

// v = (a / w) sin(w t) sin^2(pi t / T) over the CoM window's T: its acceleration is a sin-like
// wave of amplitude about a, starting and ending at rest.
// The same wave over the creep check's window (slip.creep_check excited), so that both windows
// see the same motion.
Vec3 WrenchAwareController::excitation_velocity() const {
  const ComParams& cp = params_.com;
  if (!(cp.excitation_accel_m_per_s2 > 0.0)) return Vec3::Zero();
  if (phase_ == Phase::kComWindow) {
    const double t = com_window_time_s();
    const double taper = com_window_taper(t);
    return taper < 0.0 ? Vec3::Zero() : excitation_wave(t, taper);
  }
  if (phase_ != Phase::kCreepWindow || segment_.check_start_s < 0.0) return Vec3::Zero();
  const double t = check_window_time_s();
  const double window_s = params_.slip.check_window_s;
  if (t <= 0.0 || t >= window_s) return Vec3::Zero();
  return excitation_wave(t, std::sin(kPi * t / window_s));
}

// Time into the CoM window: the compensation's ramp and com.delay_s after the mass lock.
double WrenchAwareController::com_window_time_s() const {
  return segment_.time_s - (params_.mass.compensation_ramp_s + params_.com.delay_s);
}

// The excitation's angular frequency w = 2 pi f [rad/s].
double WrenchAwareController::excitation_angular_frequency() const {
  return 2.0 * kPi * params_.com.excitation_frequency_Hz;
}

// The wave at t [s] under the taper's square root `taper`.
Vec3 WrenchAwareController::excitation_wave(double t, double taper) const {
  const ComParams& cp = params_.com;
  const double w = excitation_angular_frequency();
  const Vec3 d = normal_part(cp.excitation_direction_base, up_unit());
  if (!(d.norm() > 0.0)) return Vec3::Zero();
  const double amplitude = cp.excitation_accel_m_per_s2 / w;
  if (cp.excitation_pattern == ExcitationPattern::kLine)
    return amplitude * std::sin(w * t) * taper * taper * d.normalized();
  // And a quarter period later across it: the acceleration turns at constant magnitude a.
  const Vec3 along = d.normalized();
  return circle_excitation_velocity(cp.excitation_accel_m_per_s2, w, t, taper, along,
                                    up_unit().cross(along));
}

Vec3 circle_excitation_velocity(double accel_m_per_s2, double w_rad_per_s, double t, double taper,
                                const Vec3& along, const Vec3& across) {
  const double w = w_rad_per_s;
  return accel_m_per_s2 / w * taper * taper * (std::sin(w * t) * along - std::cos(w * t) * across);
}

// sin(pi t / T) over T = window_s; with com.target_std_m its first half, 1 over the hold, and the
// second half after it.
double WrenchAwareController::com_window_taper(double t) const {
  const double window_s = params_.com.window_s;
  const double half = 0.5 * window_s;
  if (t <= 0.0 || t >= com_window_end_s()) return -1.0;
  if (!(params_.com.target_std_m > 0.0) || t < half) return std::sin(kPi * t / window_s);
  if (!segment_.com_hold.done || t < half + segment_.com_hold.length_s) return 1.0;
  return std::sin(kPi * (t - segment_.com_hold.length_s) / window_s);
}

double WrenchAwareController::com_window_end_s() const {
  const ComParams& cp = params_.com;
  if (!(cp.target_std_m > 0.0)) return cp.window_s;
  // Open-ended until the hold is decided.
  return segment_.com_hold.done ? cp.window_s + segment_.com_hold.length_s
                                : cp.max_window_s + cp.window_s;
}

// Once per excitation period from the taper's first half on (every window_s / 2 without an
// excitation): the hold ends at the target, when the std stopped falling, or before the cap.
void WrenchAwareController::check_com_hold(double t) {
  const ComParams& cp = params_.com;
  const double half = 0.5 * cp.window_s;
  if (segment_.com_hold.done || t < half) return;
  const double period =
      cp.excitation_accel_m_per_s2 > 0.0 ? 1.0 / cp.excitation_frequency_Hz : half;
  const double hold_s = segment_.com_hold.checks * period;
  if (t < half + hold_s) return;
  double std_h = HUGE_VAL;
  if (com_.samples > 0) {
    const Vec3 std_m = axis_std(com_covariance(), com_);
    if (std::isfinite(std_m.x()) && std::isfinite(std_m.y()))
      std_h = std::max(std_m.x(), std_m.y());
  }
  const bool reached = std_h <= cp.target_std_m;
  const bool stalled =
      segment_.com_hold.checks > 0 && !(std_h < 0.99 * segment_.com_hold.last_std_m);
  const bool capped = cp.window_s + hold_s + period > cp.max_window_s;
  segment_.com_hold.last_std_m = std_h;
  ++segment_.com_hold.checks;
  if (reached || stalled || capped) {
    segment_.com_hold.done = true;
    segment_.com_hold.length_s = hold_s;
  }
}

}  // namespace wabench::controller
