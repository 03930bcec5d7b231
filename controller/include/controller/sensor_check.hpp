#pragma once
/// The force/torque sensor as the tare windows measure it, against what controller.sensor says.
///
/// Each tare window (start-up, before each grasp) measures, per wrench component, the white
/// noise per raw sample (from successive differences) and the bias (the window's mean). Two
/// successive tares give the drift: a random walk of rate q moves the bias by a change of
/// variance q^2 (gap + T_1 / 3 + T_2 / 3) between the windows' means, plus the means' own white
/// noise sigma^2 / n each. The uncertainty the controller reports (mass and CoM) then uses, per
/// component,
/// - white noise: the measured value where it exceeds the configured one;
/// - drift: the measured rate where the change of the bias exceeds what the configured rate
///   explains beyond its sampling spread (below): a rate from two tares is one degree of
///   freedom per component, too noisy to take as it comes (its 1 sigma spans a factor of 3);
/// and, as the covariance model is isotropic, the rms over each triple (force, torque).
///
/// A component exceeds the configured sensor when its statistic passes the 99 % bound of its own
/// sampling spread: sigma_hat^2 / sigma^2 against a chi-square of 2 n_d / 3 degrees of freedom
/// (n_d differences; successive differences of white noise are correlated) and sum dB^2 / var
/// against a chi-square of one degree per pair of tares; the 1 % is shared among the twelve
/// components of every tare of a run (Bonferroni), so that a sensor as configured warns in at
/// most 1 % of the runs. Real-time safe: add_tare() neither allocates nor throws.

#include <cstdint>
#include <string>

#include "controller/diagnostics.hpp"
#include "controller/math.hpp"
#include "controller/params.hpp"
#include "controller/wrench_conditioning.hpp"

namespace wabench::controller {

/// Bits of SensorDiagnostics::exceeded: white noise of force x, y, z, torque x, y, z (bits 0-5)
/// and drift of the same (bits 6-11).
namespace sensor_component {
constexpr int kCount = 12;
constexpr std::uint32_t kNoise = 0x03Fu;
constexpr std::uint32_t kDrift = 0xFC0u;
}  // namespace sensor_component

/// "force_x_noise|torque_z_drift" etc. (sensor_component bits); allocates, for reports only.
std::string describe_sensor_components(std::uint32_t bits);

/// P(X > x) for X chi-square with `dof` (> 0, not necessarily whole) degrees of freedom.
double chi_square_survival(double x, double dof);
/// The x with chi_square_survival(x, dof) = p, 0 < p < 1.
double chi_square_upper_quantile(double p, double dof);

class SensorCheck {
 public:
  /// configured: controller.sensor; use_measured: let the measurement raise the noise the
  /// uncertainty uses (controller.sensor.use_measured); else the configured values only (the
  /// check and its warning still run). tares_per_run: start-up and one per layer.
  SensorCheck(const SensorNoiseParams& configured, bool use_measured, int tares_per_run);

  /// A new run: no tare yet.
  void reset();
  /// A finished tare window: its measurement, when it ended and how long it was [s].
  void add_tare(const TareMeasurement& tare, double end_s, double window_s);

  /// The noise and drift the uncertainty uses (see the file comment).
  const SensorNoiseParams& effective() const { return effective_; }
  /// sensor_component bits of the components measured above the configured sensor so far.
  std::uint32_t exceeded() const { return exceeded_; }

  void fill(SensorDiagnostics& d) const;

 private:
  void update_effective();

  SensorNoiseParams configured_;
  bool use_measured_;
  int tares_per_run_;
  double per_component_share_;  // of the false warnings, per component and tare
  SensorNoiseParams effective_;
  std::uint32_t exceeded_ = 0;
  int tares_ = 0;
  TareMeasurement last_;
  double last_end_s_ = 0.0;
  double last_window_s_ = 0.0;
  Vec6 white_std_ = Vec6::Zero();  // the last tare's, per component
  // Per component over the successive pairs of tares: sum of (dB^2 - the means' white noise),
  // sum of the time the drift had, and sum of dB^2 / its variance under the configured rate.
  Vec6 drift_excess_sum_ = Vec6::Zero();
  Vec6 drift_time_sum_ = Vec6::Zero();
  Vec6 drift_statistic_ = Vec6::Zero();
  Vec6 drift_rate_ = Vec6::Constant(kNoValue);  // measured rate per component
};

}  // namespace wabench::controller
