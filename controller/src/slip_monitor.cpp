#include "controller/slip_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::controller {
namespace {

// Gross slip while carrying holds this long with the payload still held: a dropped payload's
// filtered force passes from 6 % of its weight gone to half of it in about 30 ms, and is then the
// loss check's.
constexpr double kGrossSlipDebounce_s = 0.05;
// Lift-off: the first sample whose force carries this share of m_hat g; the lift's check begins
// kLiftCheckDelay_s later (the filtered force still lags the weight's transfer from the table)
// and its drift is the mean from kLiftSettle_s after lift-off on.
constexpr double kLiftShare = 0.9;
constexpr double kLiftCheckDelay_s = 0.08;
constexpr double kLiftSettle_s = 0.25;
constexpr double kRadToDeg = 57.29577951308232;

}  // namespace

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

namespace {

// The one-parameter fit from the centred sums of both rows over n samples each (n >= 3):
// regressor squared gg, regressor times torque gy, torque squared yy.
TiltRegression::Result tilt_from_sums(double n, double gg, double gy, double yy,
                                      double filter_correlation) {
  TiltRegression::Result r;
  r.samples = static_cast<int>(n);
  if (!(gg > 0.0)) return r;
  r.r_z_m = gy / gg;
  const double rss = std::max(0.0, yy - r.r_z_m * gy);
  const double dof = 2.0 * n - 3.0;
  r.white_std_m = std::sqrt(rss / dof / gg * filter_correlation);
  r.excitation_N = std::sqrt(gg / n);
  r.valid = true;
  return r;
}

TiltRegression::Result too_few_samples(double n) {
  TiltRegression::Result r;
  r.samples = static_cast<int>(n);
  return r;
}

}  // namespace

TiltRegression::Result TiltRegression::solve(double filter_correlation) const {
  if (x_.n < 3.0) return too_few_samples(x_.n);
  return tilt_from_sums(x_.n, x_.cgg() + y_.cgg(), x_.cgy() + y_.cgy(), x_.cyy() + y_.cyy(),
                        filter_correlation);
}

void DeferredTiltFit::Row::add(double gi, double ai, double bi) {
  n += 1.0;
  g += gi;
  gg += gi * gi;
  a += ai;
  b += bi;
  ga += gi * ai;
  gb += gi * bi;
  aa += ai * ai;
  ab += ai * bi;
  bb += bi * bi;
}

void DeferredTiltFit::reset() {
  x_ = Row{};
  y_ = Row{};
}

void DeferredTiltFit::add(const Vec3& f, const Vec3& tau) {
  x_.add(-f.y(), tau.x(), f.z());
  y_.add(f.x(), tau.y(), f.z());
}

TiltRegression::Result DeferredTiltFit::solve(double r_x, double r_y,
                                              double filter_correlation) const {
  if (x_.n < 3.0) return too_few_samples(x_.n);
  const double kx = -r_y;
  const double ky = r_x;
  return tilt_from_sums(x_.n, x_.cgg() + y_.cgg(), x_.cgy(kx) + y_.cgy(ky), x_.cyy(kx) + y_.cyy(ky),
                        filter_correlation);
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
  const Vec3 a = up_unit.cross(normal_part(r_m, up_unit));
  return a.norm() > 0.0 ? Vec3(a.normalized()) : Vec3::Zero();
}

SlipMonitor::SlipMonitor(const SlipParams& params, const Vec3& gravity_base,
                         double filter_correlation, double force_noise_std_N, int lift_capacity)
    : params_(params),
      gravity_base_(gravity_base),
      filter_correlation_(filter_correlation),
      force_noise_std_N_(force_noise_std_N),
      lift_recorder_(lift_capacity) {}

void SlipMonitor::reset() {
  lift_recorder_.reset();
  tilt_regression_.reset();
  tilt_fit_ = TiltRegression::Result{};
  creep_window_s_ = 0.0;
  gross_slip_s_ = 0.0;
  creep_checked_ = false;
  levelling_ = false;
  residual_N_ = kNoValue;
  residual_max_N_ = 0.0;
  r_z_std_m_ = kNoValue;
  tilt_deg_ = kNoValue;
  detected_s_ = kNoValue;
  lock_fit_.reset();
  check_fit_.reset();
  reference_ = TiltRegression::Result{};
  lock_com_m_.setZero();
  lock_lever_base_.setZero();
  r_z_change_m_ = kNoValue;
  r_z_change_std_m_ = kNoValue;
  r_z_check_m_ = kNoValue;
}

double SlipMonitor::gross_residual_limit_N(const Sample& s) const {
  const SlipParams& sp = params_;
  // Well above the filtered force noise too: 5 sigma of its norm over three axes, as
  // controller.sensor states it or as the last tare window measured it, whichever is larger.
  const double stated_N = std::sqrt(3.0 / filter_correlation_) * force_noise_std_N_;
  const double noise_N = 5.0 * std::max(stated_N, s.tare_force_noise_N);
  const double payload_weight_N = s.mass_kg * gravity_base_.norm();
  return std::max({sp.gross_residual_floor_N, sp.gross_residual_share * payload_weight_N, noise_N});
}

SlipMonitor::Event SlipMonitor::update(const Sample& s, const PhaseTraits& traits) {
  const SlipParams& sp = params_;
  Event e;
  residual_N_ = kNoValue;
  if (sp.detection && traits.gross_slip_check && s.mass_locked) {
    residual_N_ = newton_residual_.update(s.force_residual, s.dt, sp.residual_time_constant_s,
                                          sp.drift_time_constant_s, true);
    residual_max_N_ = std::max(residual_max_N_, residual_N_);
    // A payload force that vanished is the loss check's (payload_lost), not slip.
    gross_slip_s_ =
        s.payload_held && residual_N_ > gross_residual_limit_N(s) ? gross_slip_s_ + s.dt : 0.0;
    if (gross_slip_s_ >= kGrossSlipDebounce_s) {
      detected_s_ = s.time_s;
      e.slipping = true;
      return e;
    }
  }
  if (sp.detection && sp.creep_check == CreepCheck::kTransport && traits.creep_check &&
      !creep_checked_) {
    // The measured wrench: the force drift since the tare is constant over the short window, so
    // its share of the torque is taken up by the fit's offsets and no mass error enters.
    tilt_regression_.add(s.f_base, s.tau_tcp_base, s.com_used_m.x(), s.com_used_m.y());
    tilt_fit_ = tilt_regression_.solve(filter_correlation_);
    creep_window_s_ += s.dt;
    if (creep_window_s_ >= sp.creep_window_s) return check_creep(s);
  }
  return e;
}

// End of the creep window: r_z below the grasped height by more than creep_sigma std means the
// payload turned about the grasp. Base z is taken as up (the regression's rows are base x, y).
SlipMonitor::Event SlipMonitor::check_creep(const Sample& s) {
  const SlipParams& sp = params_;
  Event e;
  creep_checked_ = true;
  if (!tilt_fit_.valid) return e;
  r_z_std_m_ = std::hypot(tilt_fit_.white_std_m, sp.r_z_model_std_m);
  if (!sp.com_height_m) return e;  // no grasped height to compare with
  const double com_height_m = *sp.com_height_m;
  const Vec3 r_est(s.com_used_m.x(), s.com_used_m.y(), tilt_fit_.r_z_m);
  const double tilt_rad = tilt_from_com(r_est, com_height_m, Vec3::UnitZ());
  tilt_deg_ = tilt_rad * kRadToDeg;
  if (!(tilt_fit_.r_z_m - com_height_m < -sp.creep_sigma * r_z_std_m_) ||
      !resolves_turns(r_est, sp.creep_sigma * r_z_std_m_))
    return e;
  return judge_tilt(r_est, tilt_rad, s.time_s);
}

// A turn sinks the CoM by |r_h| sin(theta): with the CoM near the grasp axis even a gross turn
// sinks it less than the threshold, and a change of noise size would read as a turn of tens of
// degrees (to be levelled or called gross slip). There the check judges nothing.
bool SlipMonitor::resolves_turns(const Vec3& r_m, double threshold_m) const {
  return r_m.head<2>().norm() * std::sin(params_.gross_tilt_deg / kRadToDeg) > threshold_m;
}

SlipMonitor::Event SlipMonitor::judge_tilt(const Vec3& r_est, double tilt_rad, double time_s) {
  const SlipParams& sp = params_;
  Event e;
  const Vec3 up = Vec3::UnitZ();
  e.creep = true;
  detected_s_ = time_s;
  if (tilt_deg_ > sp.gross_tilt_deg) {
    e.slipping = true;
    return e;
  }
  if (sp.handling != SlipHandling::kLevel) return e;
  // Turn tool and payload back by the tilt about the axis the CoM sank about; eq. 17 then takes
  // the levelled offset.
  const Mat3 back = Eigen::AngleAxisd(-tilt_rad, sinking_axis(r_est, up)).toRotationMatrix();
  e.level = true;
  e.turn_back_base = back;
  levelling_ = true;
  e.com_levelled_m = back * r_est;
  return e;
}

namespace {

// The sensor-origin torque tau + lever x f and the accelerometer's payload force -m_hat s: the
// force sensor's drift since the tare then enters neither, and a mass error scales r about the
// sensor by m / m_hat in both windows alike, so r_z's change keeps it only as a 1 % scale.
void add_sensor_sample(DeferredTiltFit& fit, const SlipMonitor::Sample& s) {
  fit.add(-s.mass_kg * s.specific_force_base, s.tau_tcp_base + s.lever_base.cross(s.f_base));
}

}  // namespace

void SlipMonitor::add_lock_sample(const Sample& s) {
  add_sensor_sample(lock_fit_, s);
}

void SlipMonitor::lock_reference(const Vec3& r_lock_m, const Vec3& lever_base, double mass_ratio) {
  lock_com_m_ = r_lock_m;
  lock_lever_base_ = lever_base;
  reference_ = solve_about_tcp(lock_fit_);
  if (mass_ratio != 1.0 && reference_.valid) {
    // r_z about the sensor scales with 1 / m_hat: as the check's mass would have given it.
    const double z_sensor = (reference_.r_z_m + lever_base.z()) * mass_ratio;
    reference_.r_z_m = z_sensor - lever_base.z();
    reference_.white_std_m *= mass_ratio;
  }
}

// r about the sensor is r + lever (r_x, r_y as locked); the fit's r_z about the TCP is its z
// less the lever's.
TiltRegression::Result SlipMonitor::solve_about_tcp(const DeferredTiltFit& fit) const {
  const Vec3 r_sensor = lock_com_m_ + lock_lever_base_;
  TiltRegression::Result r = fit.solve(r_sensor.x(), r_sensor.y(), filter_correlation_);
  if (r.valid) r.r_z_m -= lock_lever_base_.z();
  return r;
}

void SlipMonitor::add_check_sample(const Sample& s) {
  add_sensor_sample(check_fit_, s);
}

// End of the check window: r_z below the lock's by more than creep_sigma of the change's std.
SlipMonitor::Event SlipMonitor::finish_check(const Sample& s) {
  const SlipParams& sp = params_;
  Event e;
  if (!sp.detection || !reference_.valid) return e;
  const TiltRegression::Result check = solve_about_tcp(check_fit_);
  if (!check.valid) return e;
  r_z_check_m_ = check.r_z_m;
  r_z_change_m_ = check.r_z_m - reference_.r_z_m;
  r_z_change_std_m_ = std::sqrt(reference_.white_std_m * reference_.white_std_m +
                                check.white_std_m * check.white_std_m +
                                sp.r_z_change_model_std_m * sp.r_z_change_model_std_m);
  // The lock's r_z (about the TCP, rank 3 under the excitation) is the grasped height; the
  // sensor fit's own absolute r_z carries the mass error times the lever.
  const Vec3 r_grasped = lock_com_m_;
  const Vec3 r_now = r_grasped + r_z_change_m_ * Vec3::UnitZ();
  const double tilt_rad = tilt_from_com(r_now, r_grasped.z(), Vec3::UnitZ());
  tilt_deg_ = tilt_rad * kRadToDeg;
  // A turn within the level tolerance is none the controller would act on (and, without noise,
  // a rounding-size change would pass a zero std).
  if (!(r_z_change_m_ < -sp.creep_sigma * r_z_change_std_m_) ||
      !(tilt_deg_ > sp.level_tolerance_deg) ||
      !resolves_turns(r_grasped, sp.creep_sigma * r_z_change_std_m_))
    return e;
  return judge_tilt(r_now, tilt_rad, s.time_s);
}

void SlipMonitor::record_lift(const Vec3& f_base, const Vec3& specific_force_base, double dt) {
  lift_recorder_.add(f_base, specific_force_base, dt);
}

// The lift, replayed with the locked mass: a payload that moved in the grasp while the weight
// came onto it is gross slip.
bool SlipMonitor::lift_slipped(const Sample& s) {
  const SlipParams& sp = params_;
  if (!sp.detection) return false;
  const LiftRecorder::Check c =
      lift_recorder_.check(s.mass_kg, gravity_base_, kLiftShare, kLiftCheckDelay_s, kLiftSettle_s,
                           sp.residual_time_constant_s, sp.drift_time_constant_s);
  if (c.lift_off_s < 0.0) {
    // No lift seen in the window (e.g. the weight came on before it): follow from here.
    newton_residual_.start(s.force_residual);
    return false;
  }
  newton_residual_ = c.residual;
  residual_N_ = c.max_deviation_N;
  residual_max_N_ = std::max(residual_max_N_, c.max_deviation_N);
  if (c.max_deviation_N > gross_residual_limit_N(s)) {
    detected_s_ = s.time_s;
    return true;
  }
  return false;
}

bool SlipMonitor::levelled(const Mat3& R_target_base, const Mat3& R_actual_base) const {
  if (!levelling_) return true;
  const double error_rad = Eigen::AngleAxisd(R_target_base * R_actual_base.transpose()).angle();
  return error_rad * kRadToDeg < params_.level_tolerance_deg;
}

void SlipMonitor::fill(CreepDiagnostics& d) const {
  d.r_z_lock_m = reference_.valid ? reference_.r_z_m : kNoValue;
  d.r_z_lock_std_m = reference_.valid ? reference_.white_std_m : kNoValue;
  d.r_z_check_m = r_z_check_m_;
  d.r_z_change_m = r_z_change_m_;
  d.r_z_change_std_m = r_z_change_std_m_;
}

void SlipMonitor::fill(SlipDiagnostics& d) const {
  d.residual_N = residual_N_;
  d.residual_max_N = residual_max_N_;
  d.r_z_m = tilt_fit_.valid ? tilt_fit_.r_z_m : kNoValue;
  d.r_z_std_m = r_z_std_m_;
  d.tilt_deg = tilt_deg_;
  d.detected_s = detected_s_;
}

}  // namespace wabench::controller
