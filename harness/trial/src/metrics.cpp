#include "harness/trial/metrics.hpp"

#include <cmath>
#include <limits>

namespace wabench::harness {
namespace {

using controller::Phase;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The controller's phase table says what a phase means.
bool transporting(Phase p) {
  return controller::phase_traits(p).transport;
}

bool holding(Phase p) {
  return controller::phase_traits(p).carrying;
}

}  // namespace

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    TrialMetricsRow row;
    auto add = [&n](const char* name, double&) { n.emplace_back(name); };
    visit(add, row);
    return n;
  }();
  return names;
}

std::vector<double> metric_values(const TrialMetricsRow& r) {
  std::vector<double> values;
  values.reserve(metric_names().size());
  auto add = [&values](const char*, double& value) { values.push_back(value); };
  visit(add, const_cast<TrialMetricsRow&>(r));  // only reads
  return values;
}

std::vector<std::string> layer_metric_names(int layers) {
  std::vector<std::string> names;
  for (int n = 0; n < layers; ++n) {
    const std::string p = "layer" + std::to_string(n) + "_";
    for (const char* m : {"actual_com_x_m", "estimated_com_x_m", "implemented_com_x_m", "balanced"})
      names.push_back(p + m);
  }
  return names;
}

std::vector<double> layer_metric_values(const std::vector<LayerResult>& results, int layers) {
  std::vector<double> values;
  for (int n = 0; n < layers; ++n) {
    if (n < static_cast<int>(results.size()) && results[static_cast<std::size_t>(n)].released) {
      const LayerResult& r = results[static_cast<std::size_t>(n)];
      values.insert(values.end(), {r.actual_com_x_m, r.estimated_com_x_m, r.implemented_com_x_m,
                                   !r.observed  ? kNaN
                                   : r.balanced ? 1.0
                                                : 0.0});
    } else {
      // A layer the trial has but never released failed; one it does not have is empty.
      values.insert(values.end(), 3, kNaN);
      values.push_back(n < static_cast<int>(results.size()) ? 0.0 : kNaN);
    }
  }
  return values;
}

TrialMetrics::TrialMetrics(const controller::ControllerParams& params, double equilibrium_line_x_m)
    : params_(params), line_x_m_(equilibrium_line_x_m) {
  layers_.resize(static_cast<std::size_t>(params.placement.layers));
}

void TrialMetrics::add(const controller::ControllerOutput& out, const controller::Vec3& p_tcp,
                       const trace::TraceTruth& truth) {
  const auto& d = out.diag;
  const Phase phase = d.phase;
  duration_s_ = d.time_s;
  sensor_exceeded_ |= d.sensor.exceeded;
  released_on_contact_ = (d.warnings & controller::warning::kReleasedOnContact) != 0;
  const bool first_layer = d.layer == 0;
  auto& layer = layers_.at(static_cast<std::size_t>(std::max(0, d.layer)));

  if (phase == Phase::kComWindow && last_phase_ != Phase::kComWindow && first_layer) {
    in_interval_ = true;
  }
  if (in_interval_ && d.com.samples > 0) {
    const double e = d.com.batch_m.x() - truth.com_from_tcp_base_m.x();
    const double t = p_tcp.x() - d.admittance.p_ideal_base.x();
    com_se_sum_ += e * e;
    tcp_se_sum_ += t * t;
    ++interval_samples_;
  }
  if (transporting(phase) && truth.payload_held) {
    sag_m_ = std::max(sag_m_, d.admittance.p_ideal_base.z() - p_tcp.z());
  }
  if (holding(phase) && truth.payload_held) {
    slip_rotation_deg_ = std::max(slip_rotation_deg_, truth.slip_rotation_deg);
    slip_translation_m_ = std::max(slip_translation_m_, truth.slip_translation_m);
    // fmax takes the value where one side is NaN (before the lock): NaN until a lock.
    if (first_layer)
      slip_rotation_after_lock_deg_ =
          std::fmax(slip_rotation_after_lock_deg_, truth.slip_rotation_after_lock_deg);
  }
  if (first_layer) {
    const bool slipping = (d.warnings & controller::warning::kPayloadSlipping) ||
                          (d.faults & controller::fault::kPayloadSlipping);
    if (slipping && !slip_detected_) slip_detected_s_ = d.slip.detected_s;
    slip_detected_ = slip_detected_ || slipping;
    if (std::isfinite(d.slip.tilt_deg)) slip_tilt_estimate_deg_ = d.slip.tilt_deg;
    if (std::isfinite(d.creep.r_z_change_m)) {
      creep_r_z_change_m_ = d.creep.r_z_change_m;
      creep_r_z_change_std_m_ = d.creep.r_z_change_std_m;
    }
    slip_residual_max_N_ = std::max(slip_residual_max_N_, d.slip.residual_max_N);
    grip_force_N_ = std::max(grip_force_N_, d.grip.force_N);
    if (std::isfinite(d.grip.required_force_N)) grip_required_force_N_ = d.grip.required_force_N;
  }
  // The moment of release at the place (a set-down for want of grip releases where the payload
  // was picked: no placement to measure): the fingers are commanded open in this step.
  if (phase == Phase::kRelease && last_phase_ != Phase::kRelease &&
      last_phase_ != Phase::kSetDown) {
    layer.actual_com_x_m = truth.com_from_tcp_base_m.x();
    layer.estimated_com_x_m = d.com.used_m.x();
    layer.implemented_com_x_m = params_.task.waypoints.place_m.x() - p_tcp.x();
    layer.release_com_to_line_m = std::abs(truth.payload_com_base_m.x() - line_x_m_);
    layer.released = true;
    if (first_layer) {
      in_interval_ = false;
      released0_ = true;
      true_mass_kg_ = truth.payload_mass_kg;
      true_r_ = truth.com_from_tcp_base_m;
      mass_hat_kg_ = d.mass.mass_kg;
      r_hat_ = d.com.used_m;
      condition_ = d.com.condition_number;
      com_std_ = d.com.std_m;
      com_rank_ = d.com.rank;
      com_samples_ = d.com.samples;
      place_cmd_ = d.placement.place_cmd_base;
      release_tcp_ = p_tcp;
    }
  }
  last_phase_ = phase;
}

void TrialMetrics::set_outcome(int layer, bool balanced, double placed_com_x_base_m) {
  auto& l = layers_.at(static_cast<std::size_t>(layer));
  l.balanced = balanced;
  l.placed_com_to_line_m = balanced ? std::abs(placed_com_x_base_m - line_x_m_) : kNaN;
}

void TrialMetrics::clear_outcomes() {
  for (auto& l : layers_) {
    l.observed = false;
    l.balanced = false;
    l.placed_com_to_line_m = kNaN;
  }
}

void TrialMetrics::set_observed_outcome(int layer, bool balanced) {
  auto& l = layers_.at(static_cast<std::size_t>(layer));
  l.observed = true;
  l.balanced = balanced;
  l.placed_com_to_line_m = balanced && l.released ? l.release_com_to_line_m : kNaN;
}

TrialMetricsRow TrialMetrics::finish() const {
  TrialMetricsRow r{};
  const double nan = kNaN;
  r.duration_s = duration_s_;
  r.transport_sag_m = sag_m_;
  r.slip_rotation_deg = slip_rotation_deg_;
  r.slip_translation_m = slip_translation_m_;
  r.slip_rotation_after_lock_deg = slip_rotation_after_lock_deg_;
  r.slip_detected = slip_detected_ ? 1.0 : 0.0;
  r.slip_detected_s = slip_detected_s_;
  r.slip_tilt_estimate_deg = slip_tilt_estimate_deg_;
  r.slip_residual_max_N = slip_residual_max_N_;
  r.creep_r_z_change_m = creep_r_z_change_m_;
  r.creep_r_z_change_std_m = creep_r_z_change_std_m_;
  r.grip_force_N = grip_force_N_;
  r.grip_required_force_N = grip_required_force_N_;
  r.sensor_noisier = sensor_exceeded_ != 0 ? 1.0 : 0.0;
  r.sensor_exceeded_bits = static_cast<double>(sensor_exceeded_);
  // 0 if a layer was never released or rests nowhere; 1 if every layer rests on the support;
  // unknown while a layer has no verdict.
  bool failed = layers_.empty();
  bool all_observed = true;
  for (const auto& l : layers_) {
    failed = failed || !l.released || (l.observed && !l.balanced);
    all_observed = all_observed && l.observed;
  }
  r.balanced = failed ? 0.0 : all_observed ? 1.0 : nan;
  r.released_on_contact = released_on_contact_ ? 1.0 : 0.0;
  if (!released0_) {
    r.mass_error_kg = r.com_error_x_m = r.com_error_y_m = r.com_error_norm_m = nan;
    r.com_x_rmse_m = r.tcp_x_rmse_m = r.correction_command_error_m = nan;
    r.release_error_m = r.execution_error_m = r.release_com_to_line_m = nan;
    r.placed_com_to_line_m = r.com_condition_number = nan;
    r.com_std_x_m = r.com_std_y_m = r.com_rank = r.com_z_score_x = r.com_z_score_y = nan;
    r.com_estimate_z_m = r.com_std_z_m = r.com_error_z_m = r.com_z_score_z = nan;
    r.com_window_s = nan;
    return r;
  }
  r.mass_error_kg = mass_hat_kg_ - true_mass_kg_;
  r.com_error_x_m = r_hat_.x() - true_r_.x();
  r.com_error_y_m = r_hat_.y() - true_r_.y();
  r.com_error_norm_m = std::hypot(r.com_error_x_m, r.com_error_y_m);
  r.com_x_rmse_m = interval_samples_ > 0 ? std::sqrt(com_se_sum_ / interval_samples_) : nan;
  r.tcp_x_rmse_m = interval_samples_ > 0 ? std::sqrt(tcp_se_sum_ / interval_samples_) : nan;
  // The ideal corrected release point: eq. 17 with the true r, whether or not the trial corrects.
  controller::PlacementParams ideal_placement = params_.placement;
  ideal_placement.correction = true;
  ideal_placement.max_correction_m = HUGE_VAL;
  const auto ideal =
      controller::corrected_placement(params_.task.waypoints.place_m, true_r_, 0, ideal_placement)
          .p_cmd_base;
  r.correction_command_error_m = (place_cmd_ - ideal).head<2>().norm();
  r.release_error_m = (release_tcp_ - ideal).head<2>().norm();
  r.execution_error_m = (release_tcp_ - place_cmd_).head<2>().norm();
  r.release_com_to_line_m = layers_.front().release_com_to_line_m;
  r.placed_com_to_line_m = layers_.front().placed_com_to_line_m;
  r.com_condition_number = std::isfinite(condition_) ? condition_ : nan;
  r.com_std_x_m = com_std_.x();
  r.com_std_y_m = com_std_.y();
  r.com_rank = com_rank_;
  r.com_z_score_x = com_std_.x() > 0.0 ? r.com_error_x_m / com_std_.x() : nan;
  r.com_z_score_y = com_std_.y() > 0.0 ? r.com_error_y_m / com_std_.y() : nan;
  // r_z where the controller reports a std for it (rank 3 under the excitation).
  const bool z_observed = std::isfinite(com_std_.z());
  r.com_estimate_z_m = z_observed ? r_hat_.z() : nan;
  r.com_std_z_m = z_observed ? com_std_.z() : nan;
  r.com_error_z_m = z_observed ? r_hat_.z() - true_r_.z() : nan;
  r.com_z_score_z = z_observed && com_std_.z() > 0.0 ? r.com_error_z_m / com_std_.z() : nan;
  r.com_window_s = com_samples_ * params_.safety.nominal_period_s;
  return r;
}

}  // namespace wabench::harness
