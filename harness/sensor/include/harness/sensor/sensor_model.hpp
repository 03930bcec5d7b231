#pragma once
/// The simulator's sensor model: turns what the physics knows at one 500 Hz instant into what a
/// UR5e would report over RTDE (controller::ControllerInput).
///
/// Wrench path, per component and in this order: truth + bias (a constant drawn once per seed
/// plus a random walk) + white noise, rounded to the nearest quantum, clamped at +-range, then
/// delayed by latency_samples. The accelerometer gets bias + white noise and the same delay.
/// Joint and TCP states, the timestamp and the gripper state pass through undelayed: a UR
/// reports actual_q / actual_TCP_pose / actual_TCP_speed from the joint encoders (forward
/// kinematics, no filter) in the same cycle, whereas the F/T signal goes through the sensor's
/// own electronics and filtering, so it is the path that lags.
///
/// Conventions (README): the wrench is what the bodies beyond the sensor exert ON the robot, in
/// the sensor frame, torque about the sensor origin; the accelerometer reports specific force
/// a - g in the sensor frame (at rest +9.81 m/s^2 along the axis pointing up).
///
/// Every noise source has its own random stream seeded from the master seed through a SplitMix64
/// mixer, and every stream is drawn every sample whatever its sigma, so changing one noise level
/// (or setting it to zero) leaves the other sources' draws bit-identical, and the same seed
/// gives a bit-identical output stream.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "controller/controller.hpp"

namespace wabench::harness {

using controller::Vec3;
using controller::Vec6;

/// What the physics knows at one physics/control instant.
struct SensorTruth {
  double timestamp_s = 0.0;            ///< simulation time [s]
  Vec6 q_rad = Vec6::Zero();           ///< joint positions [rad]
  Vec6 qd_rad_per_s = Vec6::Zero();    ///< joint velocities [rad/s]
  Vec6 tcp_pose_base = Vec6::Zero();   ///< TCP in base: x y z [m], rotation vector [rad]
  Vec6 tcp_speed_base = Vec6::Zero();  ///< TCP twist in base: v [m/s], w [rad/s]
  /// True wrench ON the robot, sensor frame, torque about the sensor origin [N, N m].
  Vec6 wrench_sensor = Vec6::Zero();
  /// True specific force a - g of the sensor (tool), sensor frame [m/s^2].
  Vec3 specific_force_sensor = Vec3(0.0, 0.0, 9.81);
  controller::GripperState gripper;  ///< passed through as reported
};

/// Largest latency the ring buffer holds [samples] (64 ms at 500 Hz).
constexpr int kMaxLatencySamples = 32;

/// Sensor imperfections. The defaults are the "ur5e" preset (see sensor_preset()).
/// A sigma, quantum or range of 0 switches that effect off.
struct SensorParams {
  /// White force noise, per sample and axis [N].
  double force_noise_std_N = 0.1;
  /// White torque noise, per sample and axis [N m].
  double torque_noise_std_Nm = 0.005;
  /// Constant force bias, drawn once per seed, per axis [N].
  double force_bias_std_N = 2.0;
  /// Constant torque bias, drawn once per seed, per axis [N m].
  double torque_bias_std_Nm = 0.05;
  /// Force bias random walk: its std grows as this * sqrt(t) [N/sqrt(s)].
  double force_drift_N_per_sqrt_s = 0.1;
  /// Torque bias random walk: its std grows as this * sqrt(t) [N m/sqrt(s)].
  double torque_drift_Nm_per_sqrt_s = 0.002;
  /// Force resolution, readings rounded to the nearest multiple [N] (0 = off).
  double force_quantum_N = 0.01;
  /// Torque resolution, readings rounded to the nearest multiple [N m] (0 = off).
  double torque_quantum_Nm = 0.0005;
  /// Force saturation, +- per component [N] (0 = off).
  double force_range_N = 50.0;
  /// Torque saturation, +- per component [N m] (0 = off).
  double torque_range_Nm = 10.0;
  /// White accelerometer noise, per sample and axis [m/s^2].
  double accel_noise_std_m_per_s2 = 0.05;
  /// Constant accelerometer bias, drawn once per seed, per axis [m/s^2].
  double accel_bias_std_m_per_s2 = 0.0;
  /// Delay of the wrench and the accelerometer (not of q, pose, speed) [samples], 0..32.
  int latency_samples = 1;
  /// Time between sample() calls; advances the drift [s].
  double sample_period_s = controller::kControlPeriod_s;
  /// Master seed of every noise stream.
  std::uint64_t seed = 1;

  /// Throws std::invalid_argument naming the field (sensor.<key>), its value and what was expected.
  void validate() const;
};

/// Field list with rules (controller/field_rules.hpp): the JSON reader and writer and
/// validate() all use it.
template <typename V>
void visit(V& v, SensorParams& p) {
  v("force_noise_std_N", p.force_noise_std_N, fields::kNonNegative);
  v("torque_noise_std_Nm", p.torque_noise_std_Nm, fields::kNonNegative);
  v("force_bias_std_N", p.force_bias_std_N, fields::kNonNegative);
  v("torque_bias_std_Nm", p.torque_bias_std_Nm, fields::kNonNegative);
  v("force_drift_N_per_sqrt_s", p.force_drift_N_per_sqrt_s, fields::kNonNegative);
  v("torque_drift_Nm_per_sqrt_s", p.torque_drift_Nm_per_sqrt_s, fields::kNonNegative);
  v("force_quantum_N", p.force_quantum_N, fields::kNonNegative);
  v("torque_quantum_Nm", p.torque_quantum_Nm, fields::kNonNegative);
  v("force_range_N", p.force_range_N, fields::kNonNegative);
  v("torque_range_Nm", p.torque_range_Nm, fields::kNonNegative);
  v("accel_noise_std_m_per_s2", p.accel_noise_std_m_per_s2, fields::kNonNegative);
  v("accel_bias_std_m_per_s2", p.accel_bias_std_m_per_s2, fields::kNonNegative);
  v("latency_samples", p.latency_samples,
    fields::range(0, kMaxLatencySamples, "an integer in 0..32 (kMaxLatencySamples)"));
  v("sample_period_s", p.sample_period_s, fields::kPositive);
  v("seed", p.seed);
}

/// Names accepted by sensor_preset(): "ideal", "ur5e", "high".
const std::vector<std::string>& sensor_preset_names();

/// A named preset (numbers and their sources in sensor_model.cpp):
///  - ideal: no noise, bias, drift, quantization, saturation or latency: exact pass-through;
///  - ur5e: a UR5e's built-in wrist sensor as measured (white noise 0.1 N), with bias and drift;
///  - high: white noise at the datasheet precision (3.5 N, 0.2 N m), a worst case; else ur5e.
/// Throws std::invalid_argument listing the valid names.
SensorParams sensor_preset(std::string_view name);

/// Sensor parameters from JSON, e.g. {"preset": "ur5e", "force_noise_std_N": 0.2}: starts from
/// the named preset if "preset" is given (else from SensorParams{}), then applies the other keys
/// strictly ("seed" as a non-negative integer). Unknown keys, bad values, an unknown preset and
/// validation failures are config::ConfigError naming "sensor.<key>".
SensorParams sensor_params_from_json(const nlohmann::json& j);

/// Every field (seed included, no "preset" key): reads back to the same struct.
nlohmann::json to_json(const SensorParams& params);

/// The sensor model. Construction validates (throws std::invalid_argument naming the field).
/// sample() is real-time safe: no allocation, no throw; state is a fixed-capacity ring buffer.
class SensorModel {
 public:
  explicit SensorModel(const SensorParams& params);

  /// Back to the state right after construction: streams re-seeded, constant biases redrawn
  /// (the same values), drift zero, delay line empty.
  void reset();

  /// One 500 Hz sample: fills every field of out from truth. The first sample after reset()
  /// fills the delay line with its own reading (a sensor that was already on and still).
  void sample(const SensorTruth& truth, controller::ControllerInput& out);

  /// True wrench bias (constant + drift) of the newest sample, sensor frame [N, N m].
  const Vec6& wrench_bias() const { return wrench_bias_; }
  /// True wrench bias contained in the wrench last written to out (latency_samples older).
  const Vec6& reported_wrench_bias() const { return reported_wrench_bias_; }
  /// True accelerometer bias, sensor frame [m/s^2] (constant per seed).
  const Vec3& accel_bias() const { return accel_bias_; }
  /// Samples taken since reset().
  std::uint64_t sample_count() const { return samples_; }

  const SensorParams& params() const { return params_; }

  /// A normal stream: xoshiro256** seeded through SplitMix64, Box-Muller for N(0, 1). Its own
  /// code, unlike std::normal_distribution, so streams are the same with every standard library.
  class NormalStream {
   public:
    NormalStream() = default;
    NormalStream(std::uint64_t master_seed, std::uint64_t stream_id);
    double next();  ///< one N(0, 1) draw

   private:
    std::uint64_t next_u64();
    std::array<std::uint64_t, 4> s_{};
    double spare_ = 0.0;
    bool has_spare_ = false;
  };

 private:
  struct Delayed {
    Vec6 wrench = Vec6::Zero();
    Vec3 accel = Vec3::Zero();
    Vec6 bias = Vec6::Zero();
  };

  SensorParams params_;
  NormalStream force_noise_, torque_noise_, force_drift_, torque_drift_, accel_noise_;
  Vec6 constant_bias_ = Vec6::Zero();
  Vec6 drift_ = Vec6::Zero();
  Vec6 wrench_bias_ = Vec6::Zero();
  Vec6 reported_wrench_bias_ = Vec6::Zero();
  Vec3 accel_bias_ = Vec3::Zero();
  std::array<Delayed, kMaxLatencySamples + 1> ring_{};
  int head_ = 0;  ///< slot of the newest entry
  std::uint64_t samples_ = 0;
};

}  // namespace wabench::harness
