#include "controller/sensor_check.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bit_names.hpp"

namespace wabench::controller {
namespace {

// The share of the runs in which a sensor as configured warns, split among the components of
// the run's tares.
constexpr double kFalseWarningShare = 0.01;

// Regularized lower incomplete gamma P(a, x) by its series (x < a + 1) and upper Q(a, x) by its
// continued fraction (modified Lentz) otherwise; both converge fast in their regions.
double gamma_p_series(double a, double x) {
  double term = 1.0 / a;
  double sum = term;
  for (int n = 1; n < 500; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double gamma_q_fraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

// Variance of the change of a random walk of rate q between the means of two windows of
// lengths t1 and t2 that are gap apart.
double walk_time(double gap_s, double t1_s, double t2_s) {
  return std::max(0.0, gap_s) + t1_s / 3.0 + t2_s / 3.0;
}

// What controller.sensor says of wrench component i (force x y z, torque x y z).
double configured_white(const SensorNoiseParams& c, int i) {
  return i < 3 ? c.force_noise_std_N : c.torque_noise_std_Nm;
}
double configured_drift(const SensorNoiseParams& c, int i) {
  return i < 3 ? c.force_drift_N_per_sqrt_s : c.torque_drift_Nm_per_sqrt_s;
}

double rms3(const Vec6& v, int start) {
  return std::sqrt(v.segment<3>(start).squaredNorm() / 3.0);
}

}  // namespace

double chi_square_survival(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  const double a = 0.5 * dof;
  const double h = 0.5 * x;
  return h < a + 1.0 ? 1.0 - gamma_p_series(a, h) : gamma_q_fraction(a, h);
}

double chi_square_upper_quantile(double p, double dof) {
  // Bisection on the survival function, which falls monotonically in x.
  double lo = 0.0;
  double hi = std::max(1.0, dof);
  while (chi_square_survival(hi, dof) > p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_survival(mid, dof) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string describe_sensor_components(std::uint32_t bits) {
  static const char* const kNames[sensor_component::kCount] = {
      "force_x_noise",  "force_y_noise",  "force_z_noise",  "torque_x_noise",
      "torque_y_noise", "torque_z_noise", "force_x_drift",  "force_y_drift",
      "force_z_drift",  "torque_x_drift", "torque_y_drift", "torque_z_drift"};
  return join_bits(bits, kNames, sensor_component::kCount);
}

SensorCheck::SensorCheck(const SensorNoiseParams& configured, bool use_measured, int tares_per_run)
    : configured_(configured),
      use_measured_(use_measured),
      tares_per_run_(tares_per_run),
      per_component_share_(kFalseWarningShare /
                           (sensor_component::kCount * std::max(1, tares_per_run))),
      effective_(configured) {}

void SensorCheck::reset() {
  *this = SensorCheck(configured_, use_measured_, tares_per_run_);
}

void SensorCheck::add_tare(const TareMeasurement& tare, double end_s, double window_s) {
  if (tare.samples == 0) return;
  const SensorNoiseParams& c = configured_;
  if (tare.differences > 0) {
    white_std_ = tare.white_std;
    const double dof = 2.0 * tare.differences / 3.0;
    const double bound = chi_square_upper_quantile(per_component_share_, dof) / dof;
    for (int i = 0; i < 6; ++i) {
      const double s = configured_white(c, i);
      if (white_std_[i] * white_std_[i] > bound * s * s) exceeded_ |= 1u << i;
    }
  }
  if (tares_ > 0) {
    const double t = walk_time(end_s - window_s - last_end_s_, last_window_s_, window_s);
    const double pairs = tares_;  // pairs of successive tares so far, this one included
    const double bound = chi_square_upper_quantile(per_component_share_, pairs);
    for (int i = 0; i < 6; ++i) {
      // The two means' own white noise, at the larger of the configured and the measured.
      const double s = std::max(configured_white(c, i), white_std_[i]);
      const double s_last = std::max(configured_white(c, i), last_.white_std[i]);
      const double white_var = s * s / tare.samples + s_last * s_last / std::max(1, last_.samples);
      const double q = configured_drift(c, i);
      const double change = tare.mean[i] - last_.mean[i];
      drift_excess_sum_[i] += change * change - white_var;
      drift_time_sum_[i] += t;
      const double var = q * q * t + white_var;
      drift_statistic_[i] += var > 0.0 ? change * change / var : (change != 0.0 ? 1e300 : 0.0);
      drift_rate_[i] = drift_time_sum_[i] > 0.0
                           ? std::sqrt(std::max(0.0, drift_excess_sum_[i]) / drift_time_sum_[i])
                           : kNoValue;
      if (drift_statistic_[i] > bound) exceeded_ |= 1u << (6 + i);
    }
  }
  last_ = tare;
  last_end_s_ = end_s;
  last_window_s_ = window_s;
  ++tares_;
  update_effective();
}

void SensorCheck::update_effective() {
  effective_ = configured_;
  if (!use_measured_ || tares_ == 0) return;
  Vec6 white;
  Vec6 drift;
  for (int i = 0; i < 6; ++i) {
    const double q = configured_drift(configured_, i);
    white[i] = std::max(configured_white(configured_, i), white_std_[i]);
    drift[i] = exceeded_ & (1u << (6 + i)) ? std::max(q, drift_rate_[i]) : q;
  }
  effective_.force_noise_std_N = rms3(white, 0);
  effective_.torque_noise_std_Nm = rms3(white, 3);
  effective_.force_drift_N_per_sqrt_s = rms3(drift, 0);
  effective_.torque_drift_Nm_per_sqrt_s = rms3(drift, 3);
}

void SensorCheck::fill(SensorDiagnostics& d) const {
  const bool measured = tares_ > 0;
  d.force_noise_N = measured ? Vec3(white_std_.head<3>()) : Vec3::Constant(kNoValue);
  d.torque_noise_Nm = measured ? Vec3(white_std_.tail<3>()) : Vec3::Constant(kNoValue);
  d.force_drift_N_per_sqrt_s = drift_rate_.head<3>();
  d.torque_drift_Nm_per_sqrt_s = drift_rate_.tail<3>();
  d.exceeded = exceeded_;
}

}  // namespace wabench::controller
