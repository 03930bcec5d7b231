#include "controller/tool_identification.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controller/wrench_conditioning.hpp"

namespace wabench::controller {
namespace {
constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* field, const std::string& expected) {
  if (!ok)
    throw std::invalid_argument(std::string("invalid value at tool_identification.") + field +
                                ": expected " + expected);
}

// The vector (tau x s summed) of sum tau s^T: the sum of the cross products.
Vec3 cross_of(const Mat3& m) {
  return Vec3(m(1, 2) - m(2, 1), m(2, 0) - m(0, 2), m(0, 1) - m(1, 0));
}

// 1 - cos over a move of length T: a velocity from rest to rest whose integral is `length`.
double smooth_speed(double t, double T, double length) {
  if (t <= 0.0 || t >= T) return 0.0;
  return length / T * (1.0 - std::cos(2.0 * kPi * t / T));
}
}  // namespace

void ToolIdentificationParams::validate(const ControllerParams& controller) const {
  require(std::isfinite(settle_s) && settle_s >= 0.5, "settle_s", "a time >= 0.5 s");
  require(std::isfinite(lift_m) && lift_m >= 0.0 && lift_m <= 0.3, "lift_m", "0-0.3 m");
  require(std::isfinite(lift_s) && lift_s >= 0.5 && lift_s <= 20.0, "lift_s", "0.5-20 s");
  require(std::isfinite(window_s) && window_s >= 2.0 && window_s <= 120.0, "window_s", "2-120 s");
  require(blocks >= 4 && blocks <= 64, "blocks", "an integer 4-64");
  const ComParams& com = controller.com;
  if (!(com.excitation_accel_m_per_s2 > 0.0))
    throw std::invalid_argument(
        "invalid value at controller.com.excitation_accel_m_per_s2: the tool identification "
        "needs an excitation (> 0)");
  require(window_s * com.excitation_frequency_Hz >= blocks, "window_s",
          "at least one excitation period per block: got " + std::to_string(window_s) + " s at " +
              std::to_string(com.excitation_frequency_Hz) +
              " Hz (controller.com.excitation_frequency_Hz) for " + std::to_string(blocks) +
              " blocks");
}

const char* tool_id_stage_name(ToolIdStage stage) {
  switch (stage) {
    case ToolIdStage::kSettle:
      return "settle";
    case ToolIdStage::kLift:
      return "lift";
    case ToolIdStage::kExcite:
      return "excite";
    case ToolIdStage::kHold:
      return "hold";
    case ToolIdStage::kReturn:
      return "return";
    case ToolIdStage::kDone:
      return "done";
    case ToolIdStage::kFault:
      return "fault";
  }
  return "unknown";
}

void ToolIdentifier::Sums::add(const Vec3& s_i, const Vec3& f_i, const Vec3& tau_i) {
  n += 1.0;
  s += s_i;
  f += f_i;
  tau += tau_i;
  ss += s_i * s_i.transpose();
  fs += f_i * s_i.transpose();
  taus += tau_i * s_i.transpose();
  ff += f_i.squaredNorm();
  tautau += tau_i.squaredNorm();
}

ToolIdentifier::Sums& ToolIdentifier::Sums::operator+=(const Sums& o) {
  n += o.n;
  s += o.s;
  f += o.f;
  tau += o.tau;
  ss += o.ss;
  fs += o.fs;
  taus += o.taus;
  ff += o.ff;
  tautau += o.tautau;
  return *this;
}

ToolIdentifier::Sums& ToolIdentifier::Sums::operator-=(const Sums& o) {
  n -= o.n;
  s -= o.s;
  f -= o.f;
  tau -= o.tau;
  ss -= o.ss;
  fs -= o.fs;
  taus -= o.taus;
  ff -= o.ff;
  tautau -= o.tautau;
  return *this;
}

// The centred fits: m from the force, c = m r from the torque (tau = s x c: [s]x c).
ToolIdentifier::Fit ToolIdentifier::fit(const Sums& sums) {
  Fit r;
  if (sums.n < 2.0) return r;
  const Vec3 s_mean = sums.s / sums.n;
  const Mat3 Sss = sums.ss - sums.n * s_mean * s_mean.transpose();
  const Mat3 Sfs = sums.fs - sums.f * s_mean.transpose();
  const Mat3 Stau_s = sums.taus - sums.tau * s_mean.transpose();
  const double info = Sss.trace();
  if (!(info > 0.0)) return r;
  r.mass_kg = -Sfs.trace() / info;
  // sum [ds]x^T [ds]x = tr(Sss) I - Sss; sum [ds]x^T dtau = sum dtau x ds.
  const Mat3 H = info * Mat3::Identity() - Sss;
  const Vec3 b = cross_of(Stau_s);
  const Eigen::LDLT<Mat3> ldlt(H);
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(H, Eigen::EigenvaluesOnly);
  if (ldlt.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-9 * eig.eigenvalues()(2)) ||
      !(std::abs(r.mass_kg) > 1e-6))
    return r;
  const Vec3 c = ldlt.solve(b);
  r.com_base_m = c / r.mass_kg;
  const double Sff = sums.ff - sums.f.squaredNorm() / sums.n;
  const double Stt = sums.tautau - sums.tau.squaredNorm() / sums.n;
  r.force_rss = std::max(0.0, Sff + 2.0 * r.mass_kg * Sfs.trace() + r.mass_kg * r.mass_kg * info);
  r.torque_rss = std::max(0.0, Stt - 2.0 * c.dot(b) + c.dot(H * c));
  r.ok = true;
  return r;
}

ToolIdentifier::ToolIdentifier(const ControllerParams& controller,
                               const ToolIdentificationParams& params)
    : controller_(controller), params_(params) {
  controller_.validate();
  params_.validate(controller_);
  const double period = controller_.safety.nominal_period_s;
  wrench_filter_ = Butterworth2<6>(controller_.conditioning.filter_cutoff_Hz, period);
  accel_filter_ = Butterworth2<3>(controller_.conditioning.filter_cutoff_Hz, period);
  reset();
}

void ToolIdentifier::reset() {
  initialized_ = false;
  stage_ = ToolIdStage::kSettle;
  time_s_ = stage_time_s_ = 0.0;
  window_start_s_ = -1.0;
  wrench_filter_.clear();
  accel_filter_.clear();
  blocks_.fill(Sums{});
  twist_.setZero();
  faults_ = 0;
  missed_periods_ = 0;
  estimate_ = ToolEstimate{};
}

void ToolIdentifier::next_stage(ToolIdStage stage) {
  stage_ = stage;
  stage_time_s_ = 0.0;
}

// The lift, the circle (v = (a / w) sin^2(pi t / T) (sin(w t) along - cos(w t) across), the CoM
// window's wave) and the return down.
Vec3 ToolIdentifier::feedforward_velocity(double t) const {
  const ComParams& com = controller_.com;
  switch (stage_) {
    case ToolIdStage::kLift:
      return smooth_speed(t, params_.lift_s, params_.lift_m) * up_;
    case ToolIdStage::kReturn:
      return -smooth_speed(t, params_.lift_s, params_.lift_m) * up_;
    case ToolIdStage::kExcite: {
      if (t >= params_.window_s) return Vec3::Zero();
      return circle_excitation_velocity(com.excitation_accel_m_per_s2,
                                        2.0 * kPi * com.excitation_frequency_Hz, t,
                                        std::sin(kPi * t / params_.window_s), along_, across_);
    }
    default:
      return Vec3::Zero();
  }
}

StepStatus ToolIdentifier::step(const ControllerInput& in, double dt_measured,
                                ControllerOutput& out) {
  if (!input_is_finite(in)) faults_ |= fault::kNonFiniteInput;
  const int periods = period_count(dt_measured, controller_.safety);
  if (periods == 0) faults_ |= fault::kBadPeriod;
  if (faults_ != 0) {
    stage_ = ToolIdStage::kFault;
    twist_.setZero();
    fill(out);
    return StepStatus::kFault;
  }
  const ToolFrames frames = tool_frames(in.tcp_pose_base, controller_.tool);
  p_tcp_ = in.tcp_pose_base.head<3>();
  if (!initialized_) {
    initialized_ = true;
    p_ref_ = p_tcp_;
    up_ = -controller_.conditioning.gravity_base_m_per_s2.normalized();
    along_ = normal_part(controller_.com.excitation_direction_base, up_).normalized();
    across_ = up_.cross(along_);
  }
  missed_periods_ += periods - 1;
  const double dt = periods * controller_.safety.nominal_period_s;
  time_s_ += dt;
  stage_time_s_ += dt;

  // The filtered wrench and specific force, base axes (the raw wrench's frame as configured).
  const Mat3& R = frames.R_base_sensor;
  Vec6 raw = in.ft_raw_wrench;
  if (controller_.tool.raw_wrench_frame == WrenchFrame::kSensor) {
    raw.head<3>() = R * in.ft_raw_wrench.head<3>();
    raw.tail<3>() = R * in.ft_raw_wrench.tail<3>();
  }
  Vec6 w_f = Vec6::Zero();
  Vec3 s_f = Vec3::Zero();
  for (int k = 0; k < periods; ++k) {
    w_f = wrench_filter_.update(raw);
    s_f = accel_filter_.update(R * in.tool_accelerometer_m_per_s2);
  }

  if (stage_ == ToolIdStage::kExcite) {
    const double share = (stage_time_s_ - 0.5 * dt) / params_.window_s;
    const int b = std::clamp(static_cast<int>(share * params_.blocks), 0, params_.blocks - 1);
    blocks_[static_cast<std::size_t>(b)].add(s_f, w_f.head<3>(), w_f.tail<3>());
  }

  // Half a period early: time sums in whole periods, up to rounding.
  const double t = stage_time_s_ + 0.5 * controller_.safety.nominal_period_s;
  switch (stage_) {
    case ToolIdStage::kSettle:
      if (t >= params_.settle_s) next_stage(ToolIdStage::kLift);
      break;
    case ToolIdStage::kLift:
      if (t >= params_.lift_s) {
        next_stage(ToolIdStage::kExcite);
        window_start_s_ = time_s_;
        R_base_sensor_ = R;
      }
      break;
    case ToolIdStage::kExcite:
      if (t >= params_.window_s) {
        finish_window();
        next_stage(ToolIdStage::kHold);
      }
      break;
    case ToolIdStage::kHold:
      if (t >= params_.settle_s) next_stage(ToolIdStage::kReturn);
      break;
    case ToolIdStage::kReturn:
      if (t >= params_.lift_s) next_stage(ToolIdStage::kDone);
      break;
    default:
      break;
  }

  const Vec3 v_ff = feedforward_velocity(stage_time_s_);
  p_ref_ += v_ff * dt;
  const Vec3 v = clamp_norm(v_ff + controller_.safety.tracking_gain_per_s * (p_ref_ - p_tcp_),
                            controller_.admittance.max_speed_m_per_s);
  twist_.head<3>() = stage_ == ToolIdStage::kDone ? Vec3::Zero() : v;
  twist_.tail<3>().setZero();
  fill(out);
  return stage_ == ToolIdStage::kDone ? StepStatus::kDone : StepStatus::kOk;
}

// The whole window's fit, and the delete-one-block jackknife's spread for its std.
void ToolIdentifier::finish_window() {
  Sums all;
  for (int b = 0; b < params_.blocks; ++b) all += blocks_[static_cast<std::size_t>(b)];
  const Fit whole = fit(all);
  estimate_.samples = static_cast<long>(all.n);
  // The motion must be there (a dry run commands none): the circle's rms |ds| is a sqrt(3/8)
  // under its sin^2 taper; a quarter of it at least.
  const Vec3 s_mean = all.s / std::max(all.n, 1.0);
  const double ds2 = (all.ss.trace() - all.n * s_mean.squaredNorm()) / std::max(all.n, 1.0);
  estimate_.excitation_rms_m_per_s2 = std::sqrt(std::max(0.0, ds2));
  const double designed = controller_.com.excitation_accel_m_per_s2 * std::sqrt(3.0 / 8.0);
  if (!whole.ok || estimate_.excitation_rms_m_per_s2 < 0.25 * designed) return;
  const Mat3 Rt = R_base_sensor_.transpose();
  const int B = params_.blocks;
  double m_sum = 0.0, m_sq = 0.0;
  Vec3 r_sum = Vec3::Zero();
  Mat3 r_sq = Mat3::Zero();
  for (int b = 0; b < B; ++b) {
    Sums rest = all;
    rest -= blocks_[static_cast<std::size_t>(b)];
    const Fit f = fit(rest);
    if (!f.ok) return;
    const Vec3 r = Rt * f.com_base_m;
    m_sum += f.mass_kg;
    m_sq += f.mass_kg * f.mass_kg;
    r_sum += r;
    r_sq += r * r.transpose();
  }
  // (B - 1) / B sum (x_b - mean)^2 = (B - 1) / B (sum x^2 - (sum x)^2 / B).
  const double k = (B - 1.0) / B;
  estimate_.mass_kg = whole.mass_kg;
  estimate_.mass_std_kg = std::sqrt(std::max(0.0, k * (m_sq - m_sum * m_sum / B)));
  estimate_.com_sensor_m = Rt * whole.com_base_m;
  estimate_.com_cov_sensor_m2 = k * (r_sq - r_sum * r_sum.transpose() / B);
  estimate_.com_std_sensor_m = estimate_.com_cov_sensor_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
  estimate_.force_residual_rms_N = std::sqrt(whole.force_rss / (3.0 * all.n));
  estimate_.torque_residual_rms_Nm = std::sqrt(whole.torque_rss / (3.0 * all.n));
  estimate_.valid = true;
}

void ToolIdentifier::fill(ControllerOutput& out) const {
  out.twist_base = twist_;
  out.accel_m_per_s2 = controller_.safety.speedl_accel_m_per_s2;
  out.gripper = GripperCommand{false, 0.0, controller_.gripper.finger_speed_m_per_s};
  ControllerDiagnostics& d = out.diag;
  switch (stage_) {
    case ToolIdStage::kSettle:
      d.phase = Phase::kStartupTare;
      break;
    case ToolIdStage::kLift:
    case ToolIdStage::kReturn:
      d.phase = Phase::kLiftClear;
      break;
    case ToolIdStage::kExcite:
    case ToolIdStage::kHold:
      d.phase = Phase::kComWindow;
      break;
    case ToolIdStage::kDone:
      d.phase = Phase::kDone;
      break;
    case ToolIdStage::kFault:
      d.phase = Phase::kFault;
      break;
  }
  d.faults = faults_;
  d.time_s = time_s_;
  d.missed_periods = missed_periods_;
  d.admittance.p_ref_base = p_ref_;
  d.wrench.f_base = wrench_filter_.value().head<3>();
  d.wrench.tau_tcp_base = wrench_filter_.value().tail<3>();
  d.wrench.specific_force_base = accel_filter_.value();
  d.mass.mass_kg = estimate_.mass_kg;
  d.mass.std_kg = estimate_.mass_std_kg;
  d.mass.samples = static_cast<int>(estimate_.samples);
  d.mass.locked = estimate_.valid;
  d.com.batch_m = R_base_sensor_ * estimate_.com_sensor_m;
  d.com.std_m = (R_base_sensor_ * estimate_.com_cov_sensor_m2 * R_base_sensor_.transpose())
                    .diagonal()
                    .cwiseMax(0.0)
                    .cwiseSqrt();
  d.com.samples = static_cast<int>(estimate_.samples);
  d.com.locked = estimate_.valid;
  d.com.rank = estimate_.valid ? 3 : 0;
}

}  // namespace wabench::controller
