#include "controller/slip_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::controller {

void NewtonResidual::start(const Vec3& drift) {
  fast_ = drift;
  slow_ = drift;
}

double NewtonResidual::update(const Vec3& residual, double dt, double fast_time_constant_s,
                              double slow_time_constant_s, bool follow_drift) {
  fast_ += (dt / (fast_time_constant_s + dt)) * (residual - fast_);
  if (follow_drift) slow_ += (dt / (slow_time_constant_s + dt)) * (residual - slow_);
  return deviation();
}

LiftRecorder::LiftRecorder(int capacity) : samples_(static_cast<std::size_t>(capacity)) {}

bool LiftRecorder::add(const Vec3& f_base, const Vec3& s_base, double dt) {
  if (count_ >= static_cast<int>(samples_.size())) return false;
  samples_[static_cast<std::size_t>(count_++)] = {f_base, s_base, dt};
  return true;
}

LiftRecorder::Check LiftRecorder::check(double mass_kg, const Vec3& gravity_base, double lift_share,
                                        double check_delay_s, double settle_s,
                                        double fast_time_constant_s,
                                        double slow_time_constant_s) const {
  Check c;
  const Vec3 down = gravity_base.normalized();
  const double carried_N = lift_share * mass_kg * gravity_base.norm();
  int lift = -1;
  double t = 0.0;
  double t_lift = 0.0;
  for (int i = 0; i < count_; ++i) {
    const Sample& s = samples_[static_cast<std::size_t>(i)];
    t += s.dt;
    if (s.f.dot(down) >= carried_N) {
      lift = i;
      t_lift = t;
      break;
    }
  }
  if (lift < 0) return c;
  c.lift_off_s = t_lift;
  // The drift: the residual's mean once the lift's transient has passed (all after lift-off if
  // the window is shorter).
  Vec3 sum = Vec3::Zero();
  Vec3 sum_all = Vec3::Zero();
  int n = 0;
  int n_all = 0;
  t = t_lift;
  for (int i = lift; i < count_; ++i) {
    const Sample& s = samples_[static_cast<std::size_t>(i)];
    const Vec3 e = s.f + mass_kg * s.s;
    sum_all += e;
    ++n_all;
    if (t - t_lift >= settle_s) {
      sum += e;
      ++n;
    }
    t += s.dt;
  }
  c.drift_N = n > 0 ? Vec3(sum / n) : Vec3(sum_all / std::max(n_all, 1));
  c.residual.start(c.drift_N);
  t = t_lift;
  for (int i = lift; i < count_; ++i) {
    const Sample& s = samples_[static_cast<std::size_t>(i)];
    const double d = c.residual.update(s.f + mass_kg * s.s, s.dt, fast_time_constant_s,
                                       slow_time_constant_s, false);
    if (t - t_lift >= check_delay_s && d > c.max_deviation_N) {
      c.max_deviation_N = d;
      c.peak_s = t;
    }
    t += s.dt;
  }
  return c;
}

void TiltRegression::Row::add(double gi, double yi) {
  n += 1.0;
  g += gi;
  gg += gi * gi;
  y += yi;
  gy += gi * yi;
  yy += yi * yi;
}

void TiltRegression::reset() {
  x_ = Row{};
  y_ = Row{};
}

void TiltRegression::add(const Vec3& f, const Vec3& tau, double r_x, double r_y) {
  x_.add(-f.y(), tau.x() - r_y * f.z());
  y_.add(f.x(), tau.y() + r_x * f.z());
}

TiltRegression::Result TiltRegression::solve(double filter_correlation) const {
  Result r;
  r.samples = static_cast<int>(x_.n);
  if (x_.n < 3.0) return r;
  const double gg = x_.cgg() + y_.cgg();
  if (!(gg > 0.0)) return r;
  const double gy = x_.cgy() + y_.cgy();
  r.r_z_m = gy / gg;
  const double rss = std::max(0.0, x_.cyy() + y_.cyy() - r.r_z_m * gy);
  const double dof = 2.0 * x_.n - 3.0;
  r.white_std_m = std::sqrt(rss / dof / gg * filter_correlation);
  r.excitation_N = std::sqrt(gg / x_.n);
  r.valid = true;
  return r;
}

double tilt_from_com(const Vec3& r_m, double grasped_height_m, const Vec3& up_unit) {
  const double z = r_m.dot(up_unit);
  const double rho = (r_m - z * up_unit).norm();
  if (!(rho > 0.0)) return 0.0;
  const double rho0 =
      std::sqrt(std::max(0.0, rho * rho + z * z - grasped_height_m * grasped_height_m));
  return std::atan2(grasped_height_m, rho0) - std::atan2(z, rho);
}

Vec3 sinking_axis(const Vec3& r_m, const Vec3& up_unit) {
  const Vec3 r_h = r_m - r_m.dot(up_unit) * up_unit;
  const Vec3 a = up_unit.cross(r_h);
  return a.norm() > 0.0 ? Vec3(a.normalized()) : Vec3::Zero();
}

}  // namespace wabench::controller
