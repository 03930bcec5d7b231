#include "controller/wrench_conditioning.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::controller {

ToolFrames tool_frames(const Vec6& tcp_pose_base, const ToolParams& tool) {
  ToolFrames frames;
  const Mat3 R_base_tcp = rotation_from_rotvec(tcp_pose_base.tail<3>());
  const Mat3 R_flange_tcp = rotation_from_rotvec(tool.tcp_rotvec_rad);
  const Mat3 R_base_flange = R_base_tcp * R_flange_tcp.transpose();
  frames.p_tcp_base = tcp_pose_base.head<3>();
  const Vec3 p_flange_base = frames.p_tcp_base - R_base_flange * tool.tcp_offset_m;
  frames.R_base_sensor = R_base_flange * rotation_from_rotvec(tool.sensor_rotvec_rad);
  frames.p_sensor_base = p_flange_base + R_base_flange * tool.sensor_offset_m;
  return frames;
}

WrenchConditioner::WrenchConditioner(const ConditioningParams& conditioning, const ToolParams& tool,
                                     double period_s)
    : conditioning_(conditioning),
      tool_(tool),
      period_s_(period_s),
      wrench_filter_(conditioning.filter_cutoff_Hz, period_s),
      accel_filter_(conditioning.filter_cutoff_Hz, period_s),
      settle_cycles_(
          static_cast<long>(std::ceil(1.5 / (conditioning.filter_cutoff_Hz * period_s)))) {
  const auto capacity =
      static_cast<std::size_t>(std::ceil(conditioning.tare_window_s / period_s)) + 2;
  tare_diffs_.reserve(capacity);
  scratch_.reserve(capacity);
}

void WrenchConditioner::reset() {
  wrench_filter_.clear();
  accel_filter_.clear();
  bias_sensor_.setZero();
  last_R_base_sensor_.setIdentity();
  tare_sum_.setZero();
  tare_force_sq_sum_.setZero();
  tare_count_ = 0;
  tare_force_noise_N_ = 0.0;
  tare_diffs_.clear();
  tare_measured_sum_.setZero();
  tare_measured_count_ = 0;
  cycles_since_reset_ = 0;
  last_tare_ = TareMeasurement{};
  have_prev_velocity_ = false;
  out_ = ConditionedWrench{};
}

Vec6 WrenchConditioner::tool_model_sensor(const Vec3& specific_force_sensor) const {
  Vec6 w;
  const Vec3 f = -tool_.mass_kg * specific_force_sensor;
  w.head<3>() = f;
  w.tail<3>() = tool_.com_sensor_m.cross(f);
  return w;
}

const ConditionedWrench& WrenchConditioner::update(const Vec6& raw_wrench,
                                                   const Vec3& accelerometer,
                                                   const Vec6& tcp_speed_base,
                                                   const ToolFrames& frames, int periods) {
  const double dt = periods * period_s_;
  const Mat3& R = frames.R_base_sensor;
  Vec6 wrench_sensor = raw_wrench;
  if (tool_.raw_wrench_frame == WrenchFrame::kBase) {
    wrench_sensor.head<3>() = R.transpose() * raw_wrench.head<3>();
    wrench_sensor.tail<3>() = R.transpose() * raw_wrench.tail<3>();
  }

  // Specific force in the sensor frame, before filtering, from the chosen source.
  Vec3 specific_force_sensor = accelerometer;
  if (conditioning_.acceleration_source == AccelerationSource::kTcpSpeedDerivative) {
    const Vec3 v = tcp_speed_base.head<3>();
    const Vec3 a = have_prev_velocity_ ? Vec3((v - prev_tcp_velocity_) / dt) : Vec3::Zero();
    prev_tcp_velocity_ = v;
    have_prev_velocity_ = true;
    specific_force_sensor = R.transpose() * (a - conditioning_.gravity_base_m_per_s2);
  }

  for (int k = 1; k < periods; ++k) {
    wrench_filter_.update(wrench_sensor);
    accel_filter_.update(specific_force_sensor);
  }
  last_raw_sensor_ = wrench_sensor;
  cycles_since_reset_ += periods;
  const Vec6& w = wrench_filter_.update(wrench_sensor);
  const Vec3& s_sensor = accel_filter_.update(specific_force_sensor);
  last_filtered_minus_tool_ = w - tool_model_sensor(s_sensor);
  const Vec6 c = last_filtered_minus_tool_ - bias_sensor_;

  last_R_base_sensor_ = R;
  out_.f_base = R * c.head<3>();
  const Vec3 tau_sensor_base = R * c.tail<3>();
  out_.lever_base = frames.p_tcp_base - frames.p_sensor_base;
  out_.tau_tcp_base = tau_sensor_base - out_.lever_base.cross(out_.f_base);
  out_.specific_force_base = R * s_sensor;
  out_.accel_base = out_.specific_force_base + conditioning_.gravity_base_m_per_s2;
  return out_;
}

void WrenchConditioner::begin_tare() {
  tare_sum_.setZero();
  tare_force_sq_sum_.setZero();
  tare_count_ = 0;
  tare_diffs_.clear();
  tare_measured_sum_.setZero();
  tare_measured_count_ = 0;
}

void WrenchConditioner::add_tare_sample() {
  tare_sum_ += last_filtered_minus_tool_;
  tare_force_sq_sum_ += last_filtered_minus_tool_.head<3>().cwiseAbs2();
  ++tare_count_;
  if (cycles_since_reset_ <= settle_cycles_) return;
  if (tare_measured_count_ > 0 && tare_diffs_.size() < tare_diffs_.capacity())
    tare_diffs_.push_back(last_raw_sensor_ - tare_prev_raw_);
  tare_prev_raw_ = last_raw_sensor_;
  tare_measured_sum_ += last_filtered_minus_tool_;
  ++tare_measured_count_;
}

void WrenchConditioner::add_force_bias(const Vec3& bias_base) {
  bias_sensor_.head<3>() += last_R_base_sensor_.transpose() * bias_base;
}

// Median of d^2 over the window: 2 sigma^2 x 0.4549 (the median of a chi-square of one degree)
// for white noise; then the mean of d^2 / 2 over the d within 5 sigma of it.
int WrenchConditioner::white_noise_std(int component, double& std_out) {
  constexpr double kChiSquare1Median = 0.45494;
  constexpr double kKeepSigma = 5.0;
  std_out = 0.0;
  if (tare_diffs_.empty()) return 0;
  scratch_.clear();
  for (const Vec6& d : tare_diffs_) scratch_.push_back(d[component] * d[component]);
  const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.end());
  const double first_var = *mid / (2.0 * kChiSquare1Median);
  const double limit_sq = kKeepSigma * kKeepSigma * 2.0 * first_var;
  double sum = 0.0;
  int kept = 0;
  for (const Vec6& d : tare_diffs_) {
    const double d2 = d[component] * d[component];
    if (d2 > limit_sq) continue;
    sum += d2;
    ++kept;
  }
  if (kept > 0) std_out = std::sqrt(sum / (2.0 * kept));
  return kept;
}

bool WrenchConditioner::finish_tare() {
  if (tare_count_ == 0) return false;
  const double n = static_cast<double>(tare_count_);
  bias_sensor_ = tare_sum_ / n;
  const Vec3 mean = bias_sensor_.head<3>();
  tare_force_noise_N_ = std::sqrt((tare_force_sq_sum_ / n - mean.cwiseAbs2()).cwiseMax(0.0).sum());
  last_tare_.mean =
      tare_measured_count_ > 0 ? Vec6(tare_measured_sum_ / tare_measured_count_) : Vec6::Zero();
  last_tare_.samples = tare_measured_count_;
  last_tare_.differences = tare_diffs_.empty() ? 0 : static_cast<int>(tare_diffs_.size());
  for (int c = 0; c < 6; ++c) {
    const auto kept = white_noise_std(c, last_tare_.white_std[c]);
    last_tare_.differences = std::min(last_tare_.differences, kept);
  }
  return true;
}

}  // namespace wabench::controller
