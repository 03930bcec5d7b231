// The simulator's sensor model: pass-through, noise statistics, drift growth, quantization,
// saturation, latency, determinism and stream independence, presets, JSON form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "harness/sensor/sensor_model.hpp"
#include "robot/config/json_fields.hpp"

namespace hs = wabench::harness;
namespace ctl = wabench::controller;
using hs::Vec3;
using hs::Vec6;
using nlohmann::json;

namespace {

constexpr double kDt = 0.002;

// A varied but deterministic truth at sample k: every field different from its neighbours.
hs::SensorTruth truth_at(int k) {
  const double t = kDt * k;
  hs::SensorTruth truth;
  truth.timestamp_s = 10.0 + t;
  for (int i = 0; i < 6; ++i) {
    const double phase = 0.7 * i;
    truth.q_rad[i] = 0.3 * std::sin(t + phase);
    truth.qd_rad_per_s[i] = 0.3 * std::cos(t + phase);
    truth.tcp_pose_base[i] = 0.1 * i + 0.01 * std::sin(3.0 * t + phase);
    truth.tcp_speed_base[i] = 0.03 * std::cos(3.0 * t + phase);
    truth.wrench_sensor[i] =
        (i < 3 ? 8.0 : 0.4) * std::sin(5.0 * t + phase) + (i == 2 ? -9.81 : 0.0);
  }
  truth.specific_force_sensor = Vec3(0.2 * std::sin(2.0 * t), -0.1 * std::cos(2.0 * t), 9.81);
  truth.gripper.width_m = 0.04 + 0.001 * (k % 7);
  truth.gripper.moving = (k % 3) == 0;
  truth.gripper.object_detected = (k % 5) == 0;
  return truth;
}

// Only the effect under test switched on.
hs::SensorParams quiet() {
  return hs::sensor_preset("ideal");
}

std::vector<ctl::ControllerInput> run(const hs::SensorParams& params, int samples) {
  hs::SensorModel sensor(params);
  std::vector<ctl::ControllerInput> out(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) sensor.sample(truth_at(k), out[static_cast<std::size_t>(k)]);
  return out;
}

// The raw doubles of the sensed fields, for bitwise comparison.
std::vector<double> doubles(const std::vector<ctl::ControllerInput>& stream) {
  std::vector<double> d;
  for (const auto& in : stream) {
    for (int i = 0; i < 6; ++i) d.push_back(in.ft_raw_wrench[i]);
    for (int i = 0; i < 3; ++i) d.push_back(in.tool_accelerometer_m_per_s2[i]);
  }
  return d;
}

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

struct Stats {
  double mean = 0.0;
  double std = 0.0;
};

Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(x.size() - 1));
  return s;
}

void expect_same_input(const ctl::ControllerInput& a, const hs::SensorTruth& t) {
  EXPECT_EQ(a.timestamp_s, t.timestamp_s);
  EXPECT_EQ(a.q_rad, t.q_rad);
  EXPECT_EQ(a.qd_rad_per_s, t.qd_rad_per_s);
  EXPECT_EQ(a.tcp_pose_base, t.tcp_pose_base);
  EXPECT_EQ(a.tcp_speed_base, t.tcp_speed_base);
  EXPECT_EQ(a.gripper.width_m, t.gripper.width_m);
  EXPECT_EQ(a.gripper.moving, t.gripper.moving);
  EXPECT_EQ(a.gripper.object_detected, t.gripper.object_detected);
}

std::string error_of(const json& j) {
  try {
    hs::sensor_params_from_json(j);
  } catch (const wabench::config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SensorModel, IdealPresetIsAnExactPassThrough) {
  hs::SensorModel sensor(hs::sensor_preset("ideal"));
  ctl::ControllerInput out;
  for (int k = 0; k < 500; ++k) {
    const hs::SensorTruth truth = truth_at(k);
    // Far beyond the UR5e range: the ideal sensor does not saturate either.
    hs::SensorTruth big = truth;
    if (k == 250) big.wrench_sensor[0] = 1e3;
    sensor.sample(big, out);
    expect_same_input(out, big);
    EXPECT_EQ(out.ft_raw_wrench, big.wrench_sensor) << "sample " << k;
    EXPECT_EQ(out.tool_accelerometer_m_per_s2, big.specific_force_sensor) << "sample " << k;
  }
  EXPECT_EQ(sensor.wrench_bias(), Vec6::Zero());
  EXPECT_EQ(sensor.accel_bias(), Vec3::Zero());
}

TEST(SensorModel, WhiteNoiseHasTheStatedStdAndZeroMean) {
  hs::SensorParams p = quiet();
  p.force_noise_std_N = 0.1;
  p.torque_noise_std_Nm = 0.005;
  p.accel_noise_std_m_per_s2 = 0.05;
  p.seed = 42;
  hs::SensorModel sensor(p);
  constexpr int kSamples = 20000;
  std::vector<std::vector<double>> err(9);
  ctl::ControllerInput out;
  hs::SensorTruth truth;
  truth.wrench_sensor << 1.0, -2.0, -9.81, 0.1, -0.2, 0.03;
  for (int k = 0; k < kSamples; ++k) {
    sensor.sample(truth, out);
    for (int i = 0; i < 6; ++i)
      err[static_cast<std::size_t>(i)].push_back(out.ft_raw_wrench[i] - truth.wrench_sensor[i]);
    for (int i = 0; i < 3; ++i)
      err[static_cast<std::size_t>(6 + i)].push_back(out.tool_accelerometer_m_per_s2[i] -
                                                     truth.specific_force_sensor[i]);
  }
  for (int i = 0; i < 9; ++i) {
    const double sigma =
        i < 3 ? p.force_noise_std_N : (i < 6 ? p.torque_noise_std_Nm : p.accel_noise_std_m_per_s2);
    const Stats s = stats(err[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(s.std, sigma, 0.05 * sigma) << "channel " << i;
    // 4 standard errors of the mean.
    EXPECT_LT(std::abs(s.mean), 4.0 * sigma / std::sqrt(double{kSamples})) << "channel " << i;
  }
}

TEST(SensorModel, DriftStdGrowsAsSqrtTimeAcrossSeeds) {
  hs::SensorParams p = quiet();
  p.force_drift_N_per_sqrt_s = 0.1;
  p.torque_drift_Nm_per_sqrt_s = 0.002;
  constexpr int kSeeds = 400;
  constexpr int kSamples = 501;  // 500 random-walk steps: T = 1 s
  const double t_s = (kSamples - 1) * p.sample_period_s;
  std::vector<double> force, torque;
  const hs::SensorTruth truth;
  ctl::ControllerInput out;
  for (int seed = 0; seed < kSeeds; ++seed) {
    p.seed = static_cast<std::uint64_t>(seed) + 1000;
    hs::SensorModel sensor(p);
    for (int k = 0; k < kSamples; ++k) sensor.sample(truth, out);
    for (int i = 0; i < 3; ++i) {
      force.push_back(sensor.wrench_bias()[i]);
      torque.push_back(sensor.wrench_bias()[i + 3]);
    }
    // The bias accessor is the bias in the newest reading (latency 0 here, no noise).
    EXPECT_EQ(out.ft_raw_wrench, truth.wrench_sensor + sensor.wrench_bias());
  }
  const double expected_force = p.force_drift_N_per_sqrt_s * std::sqrt(t_s);
  const double expected_torque = p.torque_drift_Nm_per_sqrt_s * std::sqrt(t_s);
  EXPECT_NEAR(stats(force).std, expected_force, 0.15 * expected_force);
  EXPECT_NEAR(stats(torque).std, expected_torque, 0.15 * expected_torque);
}

TEST(SensorModel, ConstantBiasIsDrawnOncePerSeed) {
  hs::SensorParams p = quiet();
  p.force_bias_std_N = 2.0;
  p.torque_bias_std_Nm = 0.05;
  p.accel_bias_std_m_per_s2 = 0.1;
  std::vector<double> force, torque, accel;
  const hs::SensorTruth truth;
  ctl::ControllerInput out;
  for (int seed = 0; seed < 400; ++seed) {
    p.seed = static_cast<std::uint64_t>(seed);
    hs::SensorModel sensor(p);
    const Vec6 first = sensor.wrench_bias();
    for (int k = 0; k < 50; ++k) sensor.sample(truth, out);
    EXPECT_EQ(sensor.wrench_bias(), first) << "no drift: the bias stays put";
    EXPECT_EQ(out.ft_raw_wrench, truth.wrench_sensor + first);
    EXPECT_EQ(out.tool_accelerometer_m_per_s2, truth.specific_force_sensor + sensor.accel_bias());
    for (int i = 0; i < 3; ++i) {
      force.push_back(first[i]);
      torque.push_back(first[i + 3]);
      accel.push_back(sensor.accel_bias()[i]);
    }
  }
  EXPECT_NEAR(stats(force).std, 2.0, 0.15 * 2.0);
  EXPECT_NEAR(stats(torque).std, 0.05, 0.15 * 0.05);
  EXPECT_NEAR(stats(accel).std, 0.1, 0.15 * 0.1);
}

TEST(SensorModel, QuantizationGivesMultiplesOfTheQuantum) {
  hs::SensorParams p = quiet();
  p.force_noise_std_N = 0.1;
  p.torque_noise_std_Nm = 0.005;
  p.force_quantum_N = 0.05;
  p.torque_quantum_Nm = 0.002;
  hs::SensorModel sensor(p);
  ctl::ControllerInput out;
  for (int k = 0; k < 2000; ++k) {
    const hs::SensorTruth truth = truth_at(k);
    sensor.sample(truth, out);
    for (int i = 0; i < 6; ++i) {
      const double q = i < 3 ? p.force_quantum_N : p.torque_quantum_Nm;
      const double steps = out.ft_raw_wrench[i] / q;
      EXPECT_NEAR(steps, std::round(steps), 1e-9) << "sample " << k << " axis " << i;
      // Rounded to the nearest step of the noisy value, so within half a step of the truth
      // plus the noise (6 sigma).
      EXPECT_LE(std::abs(out.ft_raw_wrench[i] - truth.wrench_sensor[i]),
                0.5 * q + 6.0 * (i < 3 ? p.force_noise_std_N : p.torque_noise_std_Nm));
    }
  }
}

TEST(SensorModel, QuantizationRoundsToTheNearestStep) {
  hs::SensorParams p = quiet();
  p.force_quantum_N = 0.5;
  p.torque_quantum_Nm = 0.1;
  hs::SensorModel sensor(p);
  hs::SensorTruth truth;
  truth.wrench_sensor << 1.2, 1.3, -1.3, 0.04, 0.06, -0.26;
  ctl::ControllerInput out;
  sensor.sample(truth, out);
  Vec6 expected;
  expected << 1.0, 1.5, -1.5, 0.0, 0.1, -0.3;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(out.ft_raw_wrench[i], expected[i], 1e-12) << i;
}

TEST(SensorModel, SaturationClampsAtTheRange) {
  hs::SensorParams p = hs::sensor_preset("ur5e");
  p.latency_samples = 0;
  hs::SensorModel sensor(p);
  hs::SensorTruth truth;
  truth.wrench_sensor << 80.0, -120.0, 49.0, 15.0, -10.5, 0.0;
  ctl::ControllerInput out;
  for (int k = 0; k < 200; ++k) {
    sensor.sample(truth, out);
    EXPECT_EQ(out.ft_raw_wrench[0], 50.0);
    EXPECT_EQ(out.ft_raw_wrench[1], -50.0);
    EXPECT_EQ(out.ft_raw_wrench[3], 10.0);
    EXPECT_EQ(out.ft_raw_wrench[4], -10.0);
    for (int i = 0; i < 6; ++i) {
      EXPECT_LE(std::abs(out.ft_raw_wrench[i]), i < 3 ? 50.0 : 10.0);
    }
  }
}

TEST(SensorModel, LatencyDelaysWrenchAndAccelerometerButNotThePose) {
  hs::SensorParams p = hs::sensor_preset("ur5e");  // with noise: the delayed draws must match
  p.seed = 7;
  constexpr int kSamples = 300;
  p.latency_samples = 0;
  const auto undelayed = run(p, kSamples);
  for (int k_delay : {1, 3, hs::kMaxLatencySamples}) {
    p.latency_samples = k_delay;
    const auto delayed = run(p, kSamples);
    for (int n = 0; n < kSamples; ++n) {
      const auto un = static_cast<std::size_t>(n);
      // Before the line has filled, the first reading repeats.
      const auto src = static_cast<std::size_t>(std::max(0, n - k_delay));
      EXPECT_EQ(delayed[un].ft_raw_wrench, undelayed[src].ft_raw_wrench)
          << "latency " << k_delay << " sample " << n;
      EXPECT_EQ(delayed[un].tool_accelerometer_m_per_s2,
                undelayed[src].tool_accelerometer_m_per_s2);
      expect_same_input(delayed[un], truth_at(n));
    }
  }
}

TEST(SensorModel, ReportedBiasFollowsTheDelayedReading) {
  hs::SensorParams p = quiet();
  p.force_drift_N_per_sqrt_s = 1.0;
  p.latency_samples = 4;
  hs::SensorModel sensor(p);
  const hs::SensorTruth truth;
  ctl::ControllerInput out;
  std::vector<Vec6> biases;
  for (int k = 0; k < 50; ++k) {
    sensor.sample(truth, out);
    biases.push_back(sensor.wrench_bias());
    const auto src = static_cast<std::size_t>(std::max(0, k - 4));
    EXPECT_EQ(sensor.reported_wrench_bias(), biases[src]);
    EXPECT_EQ(out.ft_raw_wrench, truth.wrench_sensor + biases[src]);
  }
  EXPECT_EQ(sensor.sample_count(), 50u);
}

TEST(SensorModel, SameSeedIsBitIdenticalAndDifferentSeedsDiffer) {
  hs::SensorParams p = hs::sensor_preset("ur5e");
  p.accel_bias_std_m_per_s2 = 0.02;
  p.seed = 123;
  const auto a = doubles(run(p, 1000));
  const auto b = doubles(run(p, 1000));
  EXPECT_TRUE(bit_identical(a, b));
  p.seed = 124;
  const auto c = doubles(run(p, 1000));
  EXPECT_FALSE(bit_identical(a, c));
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == c[i] ? 1u : 0u;
  EXPECT_LT(same, a.size() / 10) << "different seeds should differ almost everywhere";

  // reset() replays the stream from the start.
  p.seed = 123;
  hs::SensorModel sensor(p);
  std::vector<ctl::ControllerInput> again(1000);
  for (int k = 0; k < 400; ++k) sensor.sample(truth_at(k), again[0]);
  sensor.reset();
  for (int k = 0; k < 1000; ++k) sensor.sample(truth_at(k), again[static_cast<std::size_t>(k)]);
  EXPECT_TRUE(bit_identical(a, doubles(again)));
}

TEST(SensorModel, OneNoiseLevelDoesNotChangeAnotherSourcesDraws) {
  hs::SensorParams p = quiet();
  p.force_noise_std_N = 0.1;
  p.force_drift_N_per_sqrt_s = 0.05;
  p.force_bias_std_N = 1.0;
  p.seed = 99;
  const auto base = run(p, 2000);
  hs::SensorParams q = p;
  q.torque_noise_std_Nm = 0.3;
  q.torque_bias_std_Nm = 0.1;
  q.torque_drift_Nm_per_sqrt_s = 0.01;
  q.accel_noise_std_m_per_s2 = 0.2;
  q.accel_bias_std_m_per_s2 = 0.1;
  const auto changed = run(q, 2000);
  bool torque_changed = false;
  for (std::size_t n = 0; n < base.size(); ++n) {
    for (int i = 0; i < 3; ++i) {
      const double fa = base[n].ft_raw_wrench[i];
      const double fb = changed[n].ft_raw_wrench[i];
      ASSERT_EQ(std::memcmp(&fa, &fb, sizeof(double)), 0) << "sample " << n << " axis " << i;
      torque_changed |= base[n].ft_raw_wrench[i + 3] != changed[n].ft_raw_wrench[i + 3];
    }
  }
  EXPECT_TRUE(torque_changed);
  // And the converse: the torque draws do not depend on the force settings.
  hs::SensorParams r = q;
  r.force_noise_std_N = 1.0;
  r.force_drift_N_per_sqrt_s = 0.0;
  const auto changed_force = run(r, 2000);
  for (std::size_t n = 0; n < base.size(); ++n) {
    for (int i = 3; i < 6; ++i)
      EXPECT_EQ(changed_force[n].ft_raw_wrench[i], changed[n].ft_raw_wrench[i]);
    EXPECT_EQ(changed_force[n].tool_accelerometer_m_per_s2, changed[n].tool_accelerometer_m_per_s2);
  }
}

TEST(SensorParams, PresetsValidateAndCarryTheDocumentedNumbers) {
  for (const auto& name : hs::sensor_preset_names()) {
    EXPECT_NO_THROW(hs::sensor_preset(name).validate()) << name;
    EXPECT_NO_THROW(hs::SensorModel{hs::sensor_preset(name)}) << name;
  }
  const hs::SensorParams ideal = hs::sensor_preset("ideal");
  EXPECT_EQ(ideal.force_noise_std_N, 0.0);
  EXPECT_EQ(ideal.torque_bias_std_Nm, 0.0);
  EXPECT_EQ(ideal.force_drift_N_per_sqrt_s, 0.0);
  EXPECT_EQ(ideal.force_quantum_N, 0.0);
  EXPECT_EQ(ideal.force_range_N, 0.0);
  EXPECT_EQ(ideal.accel_noise_std_m_per_s2, 0.0);
  EXPECT_EQ(ideal.latency_samples, 0);

  const hs::SensorParams ur5e = hs::sensor_preset("ur5e");
  EXPECT_EQ(ur5e.force_noise_std_N, 0.1);
  EXPECT_EQ(ur5e.torque_noise_std_Nm, 0.005);
  EXPECT_EQ(ur5e.force_bias_std_N, 2.0);
  EXPECT_EQ(ur5e.torque_bias_std_Nm, 0.05);
  EXPECT_EQ(ur5e.force_drift_N_per_sqrt_s, 0.1);
  EXPECT_EQ(ur5e.torque_drift_Nm_per_sqrt_s, 0.002);
  EXPECT_EQ(ur5e.force_quantum_N, 0.01);
  EXPECT_EQ(ur5e.torque_quantum_Nm, 0.0005);
  EXPECT_EQ(ur5e.force_range_N, 50.0);
  EXPECT_EQ(ur5e.torque_range_Nm, 10.0);
  EXPECT_EQ(ur5e.accel_noise_std_m_per_s2, 0.05);
  EXPECT_EQ(ur5e.latency_samples, 1);
  EXPECT_EQ(ur5e.sample_period_s, 0.002);
  // "A few N over minutes": about 2.4 N std after 10 minutes.
  EXPECT_NEAR(ur5e.force_drift_N_per_sqrt_s * std::sqrt(600.0), 2.45, 0.01);

  const hs::SensorParams high = hs::sensor_preset("high");
  EXPECT_EQ(high.force_noise_std_N, 3.5);
  EXPECT_EQ(high.torque_noise_std_Nm, 0.2);
  hs::SensorParams high_as_ur5e = high;
  high_as_ur5e.force_noise_std_N = ur5e.force_noise_std_N;
  high_as_ur5e.torque_noise_std_Nm = ur5e.torque_noise_std_Nm;
  EXPECT_EQ(hs::to_json(high_as_ur5e), hs::to_json(ur5e)) << "high differs from ur5e only in noise";

  // The struct defaults are the ur5e preset.
  EXPECT_EQ(hs::to_json(hs::SensorParams{}), hs::to_json(ur5e));
}

TEST(SensorParams, UnknownPresetListsTheValidNames) {
  try {
    hs::sensor_preset("ur10");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ur10"), std::string::npos) << msg;
    for (const auto& name : hs::sensor_preset_names())
      EXPECT_NE(msg.find('"' + name + '"'), std::string::npos) << msg;
  }
}

TEST(SensorParams, ValidateNamesTheField) {
  const auto message = [](auto mutate) {
    hs::SensorParams p;
    mutate(p);
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      message([](hs::SensorParams& p) { p.force_noise_std_N = -0.1; }).find("force_noise_std_N"),
      std::string::npos);
  EXPECT_NE(message([](hs::SensorParams& p) {
              p.torque_drift_Nm_per_sqrt_s = NAN;
            }).find("torque_drift_Nm_per_sqrt_s"),
            std::string::npos);
  EXPECT_NE(message([](hs::SensorParams& p) {
              p.latency_samples = hs::kMaxLatencySamples + 1;
            }).find("sensor.latency_samples: got 33"),
            std::string::npos);
  EXPECT_NE(message([](hs::SensorParams& p) { p.latency_samples = -1; }).find("latency_samples"),
            std::string::npos);
  EXPECT_NE(message([](hs::SensorParams& p) { p.sample_period_s = 0.0; }).find("sample_period_s"),
            std::string::npos);
  EXPECT_EQ(message([](hs::SensorParams& p) { p.latency_samples = hs::kMaxLatencySamples; }), "");
  hs::SensorParams bad;
  bad.force_range_N = -1.0;
  EXPECT_THROW(hs::SensorModel{bad}, std::invalid_argument);
}

TEST(SensorParamsJson, PresetPlusOverride) {
  const auto p = hs::sensor_params_from_json(
      json::parse(R"({"preset": "high", "force_noise_std_N": 0.2, "latency_samples": 3,
                      "seed": 18446744073709551615})"));
  hs::SensorParams expected = hs::sensor_preset("high");
  expected.force_noise_std_N = 0.2;
  expected.latency_samples = 3;
  expected.seed = 18446744073709551615ULL;
  EXPECT_EQ(hs::to_json(p), hs::to_json(expected));
  EXPECT_EQ(p.torque_noise_std_Nm, 0.2) << "the preset's other values stay";
  // Without a preset, the struct defaults (= ur5e).
  EXPECT_EQ(hs::to_json(hs::sensor_params_from_json(json::object())),
            hs::to_json(hs::SensorParams{}));
  // The ideal preset, as a config would say it.
  EXPECT_EQ(hs::to_json(hs::sensor_params_from_json(json::parse(R"({"preset": "ideal"})"))),
            hs::to_json(hs::sensor_preset("ideal")));
}

TEST(SensorParamsJson, ErrorsNameThePath) {
  std::string msg = error_of(json::parse(R"({"preset": "ur5e", "force_noise_std": 0.2})"));
  EXPECT_NE(msg.find("unknown key sensor.force_noise_std"), std::string::npos) << msg;

  msg = error_of(json::parse(R"({"preset": "ur10"})"));
  EXPECT_NE(msg.find("sensor.preset"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"ur10\""), std::string::npos) << msg;
  for (const auto& name : hs::sensor_preset_names())
    EXPECT_NE(msg.find('"' + name + '"'), std::string::npos) << msg;
  EXPECT_NE(error_of(json::parse(R"({"preset": 3})")).find("sensor.preset"), std::string::npos);

  msg = error_of(json::parse(R"({"force_noise_std_N": "0.1"})"));
  EXPECT_NE(msg.find("sensor.force_noise_std_N: got \"0.1\", expected a number"), std::string::npos)
      << msg;
  EXPECT_NE(error_of(json::parse(R"({"latency_samples": 1.5})")).find("sensor.latency_samples"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"seed": -1})")).find("sensor.seed"), std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"seed": 1.5})")).find("sensor.seed"), std::string::npos);
  // Out of range after reading: validation, still naming the field and the path.
  msg = error_of(json::parse(R"({"latency_samples": 40})"));
  EXPECT_NE(
      msg.find("invalid value at sensor.latency_samples: got 40, expected an integer in 0..32"),
      std::string::npos)
      << msg;
  EXPECT_NE(error_of(json::parse("[1, 2]")).find("sensor"), std::string::npos);
  msg = error_of(json::parse(R"({"torque_noise": 1})"));
  EXPECT_NE(msg.find("unknown key sensor.torque_noise"), std::string::npos) << msg;
}

TEST(SensorParamsJson, RoundTripKeepsEveryField) {
  hs::SensorParams p = hs::sensor_preset("ur5e");
  p.force_noise_std_N = 0.1 + 0.2;  // not exact in decimal: must survive exactly
  p.torque_bias_std_Nm = 1.0 / 3.0;
  p.accel_bias_std_m_per_s2 = 0.0123456789012345;
  p.latency_samples = 5;
  p.sample_period_s = 0.008;
  p.seed = 0xDEADBEEFCAFEF00DULL;
  const json j = hs::to_json(p);
  EXPECT_FALSE(j.contains("preset"));
  EXPECT_EQ(j.size(), 15u) << "every field, seed included";
  const hs::SensorParams back = hs::sensor_params_from_json(j);
  EXPECT_EQ(hs::to_json(back), j);
  EXPECT_EQ(back.force_noise_std_N, p.force_noise_std_N);
  EXPECT_EQ(back.seed, p.seed);
  // Through text as well.
  EXPECT_EQ(hs::to_json(hs::sensor_params_from_json(json::parse(j.dump()))), j);
  // And the model built from the round-tripped struct gives the same stream.
  EXPECT_TRUE(bit_identical(doubles(run(p, 200)), doubles(run(back, 200))));
}
