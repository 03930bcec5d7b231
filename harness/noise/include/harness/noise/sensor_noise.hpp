#pragma once
/// `wabench sensor-noise`: the wrist sensor's white noise and drift, per wrench component, from a
/// still stretch of a trace (simulated or recorded on the robot), and the four scalars of the
/// controller's sensor config.
///
/// Model of one component over the stretch, samples y_k at times t_k:
///   y_k = b + w(t_k) + e_k
/// with b a constant bias (unknown and irrelevant), w a random walk of rate q (the drift:
/// Var[w(t) - w(s)] = q^2 |t - s|, unit/sqrt(s)) and e_k white noise of std sigma per sample.
/// It is the local-level model: its exact Gaussian likelihood comes from a Kalman filter started
/// diffuse (so b needs no value) in O(n); sigma^2 is concentrated out in closed form, leaving one
/// parameter, kappa = q^2 dt / sigma^2, maximized over a grid and refined. Maximum likelihood
/// uses every time scale of the stretch at once (an Allan-variance fit uses a few octaves), takes
/// the actual time steps (a missed sample is a longer step), and gives the uncertainty from the
/// same likelihood: a standard error for sigma from the observed information, a 95 %
/// profile-likelihood interval for q. When that interval reaches zero the drift is below what
/// the stretch resolves, and its upper end is reported as a bound instead of an estimate.
///
/// Quantization: when a component's readings lie on a grid (the simulated sensor rounds to
/// 0.01 N / 0.0005 N m), the grid step is found from the data and its rounding noise
/// (step^2 / 12, uniform) is removed from the white variance. Readings on fewer than three
/// levels, or with a std below half a step, do not resolve the white noise: it is reported as
/// the bound step / 2.

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace wabench::harness {

/// Random walk plus white noise fitted to one series (see the file comment).
struct NoiseFit {
  double sample_period_s = 0.0;  ///< median time step of the series [s]
  double white_std = 0.0;        ///< sigma, std per sample (maximum likelihood)
  double white_std_se = 0.0;     ///< its standard error
  double drift = 0.0;            ///< q, random-walk rate (maximum likelihood) [unit/sqrt(s)]
  double drift_low95 = 0.0;      ///< 95 % profile-likelihood interval of q
  double drift_high95 = 0.0;
  bool drift_resolved = false;  ///< the interval excludes zero; else drift_high95 is the bound
  bool constant = false;        ///< every value equal: no noise or drift to see (all zero)
  /// Lag-1 autocorrelation of the standardized innovations (about 0 when the model holds).
  double residual_lag1 = 0.0;
  /// Largest |standardized innovation| (about 4.5 for 60000 Gaussian samples) and its index.
  double max_residual = 0.0;
  std::size_t max_residual_index = 0;
};

/// Fits y sampled at times t (strictly increasing, the same length, at least 3 samples; else
/// std::invalid_argument).
NoiseFit fit_white_and_random_walk(const std::vector<double>& t, const std::vector<double>& y);

/// The grid step the values lie on (every value a whole multiple of it from the smallest), or 0
/// when they lie on none (continuous readings) or are all equal.
double detect_quantum(const std::vector<double>& y);

/// The columns of a trace the estimate reads (names in robot/trace/trace_schema.hpp).
struct NoiseTrace {
  std::string path;
  std::vector<double> time_s;                    ///< time_s
  std::array<std::vector<double>, 6> wrench;     ///< ft_raw_fx_N ... ft_raw_tz_Nm
  std::array<std::vector<double>, 6> tcp_speed;  ///< tcp_speed_vx_m_per_s ... wz_rad_per_s
  std::vector<double> gripper_moving;            ///< gripper_moving; empty if the trace lacks it
  int dropped_rows = 0;  ///< a torn last line or rows of the wrong field count, skipped
  /// Rows whose time_s equals the next row's, skipped (the last of equal ones is kept): the UR5e
  /// runner holds the controller (and its clock) at its first step until the robot program runs.
  int held_rows = 0;
};

/// Reads a trace CSV. Throws std::invalid_argument naming the file (and the line and column)
/// when it cannot be read, lacks a column, holds a cell that is not a finite number, or its
/// time_s decreases.
NoiseTrace read_noise_trace(const std::string& path);

struct SensorNoiseOptions {
  /// The stretch in trace time (time_s) [s]; either end unset: that end of the trace. Both
  /// unset: the longest still stretch, edge_trim_s trimmed at each end.
  std::optional<double> from_s, to_s;
  double still_speed_m_per_s = 0.001;   ///< still: |TCP linear speed| at most this
  double still_rate_rad_per_s = 0.001;  ///< and |TCP angular speed| at most this
  double edge_trim_s = 0.1;             ///< found stretches only: starting and stopping
  std::size_t min_samples = 200;        ///< fewer is refused (white noise to about 5 %)
};

/// One wrench component's result.
struct ComponentNoise {
  std::string name;            ///< fx, fy, fz, tx, ty, tz
  std::string unit;            ///< N or N m
  NoiseFit fit;                ///< of the readings, quantization noise included
  double quantum = 0;          ///< grid step of the readings, 0 if none
  double white_std = 0.0;      ///< sigma without the quantization noise, or the bound quantum / 2
  bool white_resolved = true;  ///< false: below the resolution; white_std is the bound
};

/// One config scalar: the rms over the three axes of its kind.
struct SensorConfigValue {
  std::string key;           ///< controller.sensor.<name>
  double value = 0.0;        ///< rounded to 3 significant digits
  bool upper_bound = false;  ///< some axis only bounded: its bound went into the rms
};

struct SensorNoiseReport {
  std::string trace;
  double from_s = 0.0, to_s = 0.0;  ///< times of the first and last sample used [s]
  std::size_t samples = 0;
  double sample_period_s = 0.0;
  std::string stretch;  ///< how the stretch was chosen
  std::array<ComponentNoise, 6> components;
  /// force_noise_std_N, torque_noise_std_Nm, force_drift_N_per_sqrt_s,
  /// torque_drift_Nm_per_sqrt_s.
  std::array<SensorConfigValue, 4> config;
  std::vector<std::string> warnings;  ///< model checks failed, rows dropped, gaps
};

/// Chooses the stretch, checks the arm is still in it and long enough, fits every component.
/// Throws std::invalid_argument naming the trace (and --from / --to) for a stretch outside the
/// trace, reversed, too short (saying the length needed), or with the arm moving.
SensorNoiseReport estimate_sensor_noise(const NoiseTrace& trace,
                                        const SensorNoiseOptions& options = {});

/// {"controller": {"sensor": {...}}} with the four values.
nlohmann::json config_snippet(const SensorNoiseReport& report);

/// The command's output: the stretch, a table per component, warnings, the config snippet.
std::string format_report(const SensorNoiseReport& report);

}  // namespace wabench::harness
