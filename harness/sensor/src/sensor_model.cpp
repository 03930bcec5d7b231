#include "harness/sensor/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "robot/config/json_fields.hpp"

namespace wabench::harness {
namespace {

// ---- presets ---------------------------------------------------------------------------------

SensorParams ideal_preset() {
  SensorParams p;
  p.force_noise_std_N = 0.0;
  p.torque_noise_std_Nm = 0.0;
  p.force_bias_std_N = 0.0;
  p.torque_bias_std_Nm = 0.0;
  p.force_drift_N_per_sqrt_s = 0.0;
  p.torque_drift_Nm_per_sqrt_s = 0.0;
  p.force_quantum_N = 0.0;
  p.torque_quantum_Nm = 0.0;
  p.force_range_N = 0.0;  // no saturation either: the reading is the truth, bit for bit
  p.torque_range_Nm = 0.0;
  p.accel_noise_std_m_per_s2 = 0.0;
  p.accel_bias_std_m_per_s2 = 0.0;
  p.latency_samples = 0;
  return p;
}

// The UR5e's built-in wrist sensor, from published measurements of it where they exist.
SensorParams ur5e_preset() {
  SensorParams p;
  // Static white noise on ft_raw_wrench measured on a UR5e: about 0.1 N sigma. It is also the
  // "moderate" force level of a published inertial-identification benchmark.
  p.force_noise_std_N = 0.1;
  // No published UR5e torque-noise measurement: the same benchmark's moderate level,
  // which keeps the measured force noise's ratio (0.1 N over a 5 cm lever).
  p.torque_noise_std_Nm = 0.005;
  // Datasheet accuracy +-4.0 N read as 2 sigma. The controller tares before each grasp, so
  // this part mostly tests that the tare happens.
  p.force_bias_std_N = 2.0;
  // A torque bias b left in the CoM fit moves r by b / (m g): 0.05 N m is 5 mm on 1 kg, a scale
  // the placement shows. Below the datasheet accuracy (+-0.3 N m) because, like the force bias,
  // the tare removes it.
  p.torque_bias_std_Nm = 0.05;
  // Zero drift of "several N over minutes to hours" (about +7 N in the 10 min after a restart):
  // 0.1 N/sqrt(s) gives a 2.4 N std after 10 min, so +7 N is a ~3 sigma cold start.
  p.force_drift_N_per_sqrt_s = 0.1;
  // 0.002 N m/sqrt(s): 0.05 N m std after 10 min, the same drift-to-bias ratio as the force.
  p.torque_drift_Nm_per_sqrt_s = 0.002;
  // Resolution not published (RTDE sends doubles): assumed 10x finer than the white noise, so
  // it only shows when the noise is switched off.
  p.force_quantum_N = 0.01;
  p.torque_quantum_Nm = 0.0005;
  // Datasheet measuring range of the UR5e wrist sensor.
  p.force_range_N = 50.0;
  p.torque_range_Nm = 10.0;
  // No published UR accelerometer figure: the benchmark's moderate acceleration level.
  p.accel_noise_std_m_per_s2 = 0.05;
  // No published figure either; a bias here goes straight into the mass estimate (eq. 8), so
  // it is a sweep parameter rather than a default.
  p.accel_bias_std_m_per_s2 = 0.0;
  // Assumed: the F/T value lags the encoder-based pose by one 2 ms cycle (sensor electronics
  // and filtering); not published.
  p.latency_samples = 1;
  // e-Series controller cycle and F/T sample rate: 500 Hz.
  p.sample_period_s = controller::kControlPeriod_s;
  return p;
}

// Datasheet precision +-3.5 N / +-0.2 N m used as the white-noise sigma: a worst case (the
// measured sigma is ~35x smaller), for robustness sweeps. Everything else as ur5e.
SensorParams high_preset() {
  SensorParams p = ur5e_preset();
  p.force_noise_std_N = 3.5;
  p.torque_noise_std_Nm = 0.2;
  return p;
}

// ---- random streams --------------------------------------------------------------------------

// Stream ids: fixed forever, so a seed keeps meaning the same draws when sources are added.
enum StreamId : std::uint64_t {
  kForceNoiseStream = 1,
  kTorqueNoiseStream = 2,
  kForceBiasStream = 3,
  kTorqueBiasStream = 4,
  kForceDriftStream = 5,
  kTorqueDriftStream = 6,
  kAccelNoiseStream = 7,
  kAccelBiasStream = 8,
};

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;

// SplitMix64 (Steele, Lea, Flood 2014): a bijective mixer; advancing by the golden gamma gives
// a sequence good enough to seed xoshiro.
std::uint64_t splitmix64(std::uint64_t& state) {
  state += kGolden;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace

// ---- SensorParams ----------------------------------------------------------------------------

void SensorParams::validate() const {
  fields::validate_fields(*this, "sensor");
}

const std::vector<std::string>& sensor_preset_names() {
  static const std::vector<std::string> names{"ideal", "ur5e", "high"};
  return names;
}

SensorParams sensor_preset(std::string_view name) {
  if (name == "ideal") return ideal_preset();
  if (name == "ur5e") return ur5e_preset();
  if (name == "high") return high_preset();
  std::string valid;
  for (const auto& n : sensor_preset_names()) valid += (valid.empty() ? "\"" : ", \"") + n + '"';
  throw std::invalid_argument("unknown sensor preset \"" + std::string(name) +
                              "\": expected one of " + valid);
}

// ---- JSON ------------------------------------------------------------------------------------

SensorParams sensor_params_from_json(const nlohmann::json& j) {
  if (!j.is_object())
    throw config::ConfigError("invalid value at sensor: got " + j.dump() + ", expected an object");
  SensorParams start;
  nlohmann::json fields = j;  // the preset is where the fields start, not a field
  if (const auto it = j.find("preset"); it != j.end()) {
    const auto& names = sensor_preset_names();
    const bool known = it->is_string() &&
                       std::find(names.begin(), names.end(), it->get<std::string>()) != names.end();
    if (!known) {
      std::string valid;
      for (const auto& n : names) valid += (valid.empty() ? "\"" : ", \"") + n + '"';
      throw config::ConfigError("invalid value at sensor.preset: got " + it->dump() +
                                ", expected a sensor preset, one of " + valid);
    }
    start = sensor_preset(it->get<std::string>());
    fields.erase("preset");
  }
  return config::read_section(fields, "sensor", start);
}

nlohmann::json to_json(const SensorParams& params) {
  return config::write_section(params);
}

// ---- NormalStream ----------------------------------------------------------------------------

SensorModel::NormalStream::NormalStream(std::uint64_t master_seed, std::uint64_t stream_id) {
  // Mix the master seed, then offset by the mixed stream id: neighbouring seeds and ids land on
  // unrelated xoshiro states.
  std::uint64_t m = master_seed;
  std::uint64_t id = stream_id;
  std::uint64_t state = splitmix64(m) ^ splitmix64(id);
  for (auto& word : s_) word = splitmix64(state);
  // xoshiro's only bad state is all zero; SplitMix64 outputs cannot all be zero, but be sure.
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = kGolden;
}

std::uint64_t SensorModel::NormalStream::next_u64() {
  // xoshiro256** 1.0 (Blackman, Vigna 2018).
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double SensorModel::NormalStream::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller on 53-bit uniforms; u1 in (0, 1] keeps log() finite.
  const double u1 = static_cast<double>((next_u64() >> 11) + 1) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

// ---- SensorModel -----------------------------------------------------------------------------

SensorModel::SensorModel(const SensorParams& params) : params_(params) {
  params_.validate();
  reset();
}

void SensorModel::reset() {
  const std::uint64_t seed = params_.seed;
  force_noise_ = NormalStream(seed, kForceNoiseStream);
  torque_noise_ = NormalStream(seed, kTorqueNoiseStream);
  force_drift_ = NormalStream(seed, kForceDriftStream);
  torque_drift_ = NormalStream(seed, kTorqueDriftStream);
  accel_noise_ = NormalStream(seed, kAccelNoiseStream);
  // Constant biases: three unit draws each from their own streams, scaled afterwards.
  NormalStream force_bias(seed, kForceBiasStream);
  NormalStream torque_bias(seed, kTorqueBiasStream);
  NormalStream accel_bias(seed, kAccelBiasStream);
  for (int i = 0; i < 3; ++i) {
    constant_bias_[i] = params_.force_bias_std_N * force_bias.next();
    constant_bias_[i + 3] = params_.torque_bias_std_Nm * torque_bias.next();
    accel_bias_[i] = params_.accel_bias_std_m_per_s2 * accel_bias.next();
  }
  drift_.setZero();
  wrench_bias_ = constant_bias_;
  reported_wrench_bias_ = constant_bias_;
  for (auto& slot : ring_) slot = Delayed{};
  head_ = 0;
  samples_ = 0;
}

void SensorModel::sample(const SensorTruth& truth, controller::ControllerInput& out) {
  const SensorParams& p = params_;

  // Bias random walk: sample k carries k steps of sample_period_s, so its std is
  // drift * sqrt(k * sample_period_s), i.e. drift * sqrt(t - t_reset).
  if (samples_ > 0) {
    const double sqrt_dt = std::sqrt(p.sample_period_s);
    for (int i = 0; i < 3; ++i) {
      drift_[i] += p.force_drift_N_per_sqrt_s * sqrt_dt * force_drift_.next();
      drift_[i + 3] += p.torque_drift_Nm_per_sqrt_s * sqrt_dt * torque_drift_.next();
    }
  }
  wrench_bias_ = constant_bias_ + drift_;

  Delayed now;
  for (int i = 0; i < 3; ++i) {
    // Every stream is drawn whatever its sigma: the draws of one source never depend on
    // another's settings.
    const double force_noise = p.force_noise_std_N * force_noise_.next();
    const double torque_noise = p.torque_noise_std_Nm * torque_noise_.next();
    const double accel_noise = p.accel_noise_std_m_per_s2 * accel_noise_.next();
    now.wrench[i] = truth.wrench_sensor[i] + wrench_bias_[i] + force_noise;
    now.wrench[i + 3] = truth.wrench_sensor[i + 3] + wrench_bias_[i + 3] + torque_noise;
    now.accel[i] = truth.specific_force_sensor[i] + accel_bias_[i] + accel_noise;
  }
  for (int i = 0; i < 6; ++i) {
    const double quantum = i < 3 ? p.force_quantum_N : p.torque_quantum_Nm;
    const double range = i < 3 ? p.force_range_N : p.torque_range_Nm;
    double w = now.wrench[i];
    if (quantum > 0.0) w = quantum * std::round(w / quantum);
    if (range > 0.0) w = std::clamp(w, -range, range);  // +-range exactly, even off the grid
    now.wrench[i] = w;
  }
  now.bias = wrench_bias_;

  // Delay line: the first sample after reset() fills it, as if the sensor had been on and still.
  constexpr int kSlots = kMaxLatencySamples + 1;
  if (samples_ == 0) {
    for (auto& slot : ring_) slot = now;
    head_ = 0;
  } else {
    head_ = (head_ + 1) % kSlots;
    ring_[static_cast<std::size_t>(head_)] = now;
  }
  const Delayed& reported =
      ring_[static_cast<std::size_t>((head_ - p.latency_samples + kSlots) % kSlots)];
  ++samples_;

  out.timestamp_s = truth.timestamp_s;
  out.q_rad = truth.q_rad;
  out.qd_rad_per_s = truth.qd_rad_per_s;
  out.tcp_pose_base = truth.tcp_pose_base;
  out.tcp_speed_base = truth.tcp_speed_base;
  out.ft_raw_wrench = reported.wrench;
  out.tool_accelerometer_m_per_s2 = reported.accel;
  out.gripper = truth.gripper;
  reported_wrench_bias_ = reported.bias;
}

}  // namespace wabench::harness
