// wabench sensor-noise's estimate: the simulator's sensor model (ur5e and ideal presets) on a
// constant wrench, written as a trace and read back through the command's code path; the fit on
// synthetic series; the grid detection; bad traces and stretches.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "harness/noise/sensor_noise.hpp"
#include "harness/sensor/sensor_model.hpp"
#include "robot/config/controller_config.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace hs = wabench::harness;
namespace ctl = wabench::controller;
namespace tr = wabench::trace;

namespace {

constexpr double kDt = 0.002;      // 500 Hz, the sensor's rate
constexpr double kStill_s = 60.0;  // the still stretch of the preset tests

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "sensor_noise_" + std::to_string(::getpid()) + "_" + name;
}

// A still arm holding a constant wrench, seen through the sensor model.
hs::SensorTruth still_truth() {
  hs::SensorTruth truth;
  truth.wrench_sensor << 3.0, -2.0, -12.0, 0.3, -0.2, 0.05;
  truth.tcp_pose_base << 0.4, -0.1, 0.3, 0.0, 3.14, 0.0;
  return truth;
}

// `seconds` of the sensor at 500 Hz on the still arm, written as a trace CSV with the project's
// trace writer (header and rows of robot/trace).
std::string write_still_trace(const hs::SensorParams& params, double seconds,
                              const std::string& name) {
  const std::string path = temp_path(name);
  tr::CsvFile file(path, tr::trace_header());
  hs::SensorModel sensor(params);
  hs::SensorTruth truth = still_truth();
  ctl::ControllerInput in;
  ctl::ControllerOutput out;
  std::string block, row;
  const long samples = std::lround(seconds / kDt);
  for (long k = 1; k <= samples; ++k) {
    truth.timestamp_s = kDt * static_cast<double>(k);
    sensor.sample(truth, in);
    out.diag.time_s = truth.timestamp_s;
    row.clear();
    tr::append_trace_row(row, {&in, &out, nullptr, nullptr});
    block += row;
    block += '\n';
    if (block.size() > (1u << 20)) {
      file.write_lines(block);
      block.clear();
    }
  }
  file.write_lines(block);
  return path;
}

// The sensor's readings of one component directly (no trace), for the seed sweep.
void sample_still(const hs::SensorParams& params, double seconds, std::vector<double>& t,
                  std::array<std::vector<double>, 6>& y) {
  hs::SensorModel sensor(params);
  hs::SensorTruth truth = still_truth();
  ctl::ControllerInput in;
  const long samples = std::lround(seconds / kDt);
  t.clear();
  for (auto& c : y) c.clear();
  for (long k = 1; k <= samples; ++k) {
    truth.timestamp_s = kDt * static_cast<double>(k);
    sensor.sample(truth, in);
    t.push_back(truth.timestamp_s);
    for (std::size_t i = 0; i < 6; ++i) y[i].push_back(in.ft_raw_wrench[static_cast<int>(i)]);
  }
}

double preset_white(const hs::SensorParams& p, std::size_t i) {
  return i < 3 ? p.force_noise_std_N : p.torque_noise_std_Nm;
}
double preset_drift(const hs::SensorParams& p, std::size_t i) {
  return i < 3 ? p.force_drift_N_per_sqrt_s : p.torque_drift_Nm_per_sqrt_s;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A small trace with only the columns the estimate reads: 500 Hz, still unless `moving` holds.
std::string minimal_trace(int rows, const std::function<bool(int)>& moving = nullptr) {
  std::string text =
      "time_s,ft_raw_fx_N,ft_raw_fy_N,ft_raw_fz_N,ft_raw_tx_Nm,ft_raw_ty_Nm,ft_raw_tz_Nm,"
      "tcp_speed_vx_m_per_s,tcp_speed_vy_m_per_s,tcp_speed_vz_m_per_s,tcp_speed_wx_rad_per_s,"
      "tcp_speed_wy_rad_per_s,tcp_speed_wz_rad_per_s\n";
  hs::SensorModel::NormalStream noise(7, 1);
  for (int k = 1; k <= rows; ++k) {
    std::string row;
    tr::append_double(row, kDt * k);
    for (int i = 0; i < 6; ++i) {
      row += ',';
      tr::append_double(row, (i < 3 ? 0.1 : 0.005) * noise.next());
    }
    const double v = moving && moving(k) ? 0.05 : 0.0;
    for (int i = 0; i < 6; ++i) row += i == 0 ? "," + std::to_string(v) : ",0";
    text += row + "\n";
  }
  return text;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// The ur5e preset (white 0.1 N / 0.005 N m, drift 0.1 N/sqrt(s) / 0.002 N m/sqrt(s), bias,
// quantization 0.01 N / 0.0005 N m, saturation, one sample of latency) on a constant wrench,
// 60 s at 500 Hz, through a trace file and the command's stretch finder (the whole trace is
// still). Margins from 60 seeds of this setup (the seed sweep below with WABENCH_NOISE_SEEDS=60):
// the white std per component has a spread (standard deviation over seeds) of 0.38-0.44 %,
// largest error 1.3 %, so 2 %; the drift per component a spread of 4.1-6.8 % (torque, whose
// random walk stands out less from its white noise), largest error 19.5 %, so 25 %; the config's
// rms over three axes 2.3 % force, 3.7 % torque, largest 5.4 % and 9.2 %, so 15 %. The 95 %
// intervals held the preset drift in 336 of 360 fits (93 %).
TEST(SensorNoise, Ur5ePresetFromATrace) {
  hs::SensorParams params = hs::sensor_preset("ur5e");
  params.seed = 1;
  const std::string path = write_still_trace(params, kStill_s, "ur5e.csv");
  const hs::SensorNoiseReport r = hs::estimate_sensor_noise(hs::read_noise_trace(path));
  std::remove(path.c_str());
  std::printf("%s", hs::format_report(r).c_str());

  EXPECT_NEAR(r.sample_period_s, kDt, 1e-12);
  EXPECT_NEAR(r.from_s, 0.1 + kDt, 1e-9);  // the trim at each end of the found stretch
  EXPECT_NEAR(r.to_s, kStill_s - 0.1, 1e-9);
  EXPECT_TRUE(r.warnings.empty());
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& c = r.components[i];
    SCOPED_TRACE(c.name);
    EXPECT_NEAR(c.quantum, i < 3 ? params.force_quantum_N : params.torque_quantum_Nm, 1e-12);
    EXPECT_TRUE(c.white_resolved);
    EXPECT_NEAR(c.white_std / preset_white(params, i), 1.0, 0.02);
    EXPECT_LT(c.fit.white_std_se / c.fit.white_std, 0.005);  // about 1 / sqrt(2 n)
    EXPECT_TRUE(c.fit.drift_resolved);
    EXPECT_NEAR(c.fit.drift / preset_drift(params, i), 1.0, 0.25);
    EXPECT_LT(c.fit.drift_low95, c.fit.drift);
    EXPECT_GT(c.fit.drift_high95, c.fit.drift);
  }
  EXPECT_EQ(r.config[0].key, "controller.sensor.force_noise_std_N");
  EXPECT_EQ(r.config[1].key, "controller.sensor.torque_noise_std_Nm");
  EXPECT_EQ(r.config[2].key, "controller.sensor.force_drift_N_per_sqrt_s");
  EXPECT_EQ(r.config[3].key, "controller.sensor.torque_drift_Nm_per_sqrt_s");
  EXPECT_NEAR(r.config[0].value / params.force_noise_std_N, 1.0, 0.02);
  EXPECT_NEAR(r.config[1].value / params.torque_noise_std_Nm, 1.0, 0.02);
  EXPECT_NEAR(r.config[2].value / params.force_drift_N_per_sqrt_s, 1.0, 0.15);
  EXPECT_NEAR(r.config[3].value / params.torque_drift_Nm_per_sqrt_s, 1.0, 0.15);
  for (const auto& v : r.config) EXPECT_FALSE(v.upper_bound) << v.key;

  // The snippet: the four keys under controller.sensor, numbers in short form.
  const nlohmann::json j = hs::config_snippet(r);
  ASSERT_EQ(j.at("controller").at("sensor").size(), 4u);
  for (const auto& v : r.config) {
    const std::string name = v.key.substr(std::string("controller.sensor.").size());
    const auto& value = j.at("controller").at("sensor").at(name);
    EXPECT_EQ(value.get<double>(), v.value);
    EXPECT_LE(value.dump().size(), 7u) << value.dump();  // 3 significant digits: "0.00198"
  }
  // It pastes into a config as is: the controller reads the four keys.
  const auto read = wabench::config::controller_params_from_json(j.at("controller"));
  EXPECT_EQ(read.sensor.force_noise_std_N, r.config[0].value);
  EXPECT_EQ(read.sensor.torque_noise_std_Nm, r.config[1].value);
  EXPECT_EQ(read.sensor.force_drift_N_per_sqrt_s, r.config[2].value);
  EXPECT_EQ(read.sensor.torque_drift_Nm_per_sqrt_s, r.config[3].value);
}

// More seeds of the setup above, straight from the sensor model (no file): every seed within the
// same margins; WABENCH_NOISE_SEEDS sets the count (default 2) and the spread is printed.
TEST(SensorNoise, Ur5ePresetAcrossSeeds) {
  const char* env = std::getenv("WABENCH_NOISE_SEEDS");
  const int seeds = env != nullptr ? std::max(1, std::atoi(env)) : 2;
  hs::SensorParams params = hs::sensor_preset("ur5e");
  std::vector<double> t;
  std::array<std::vector<double>, 6> y;
  std::array<std::vector<double>, 6> white_err, drift_err;
  std::array<std::vector<double>, 2> rms_err;
  int covered = 0;
  for (int seed = 2; seed < 2 + seeds; ++seed) {
    params.seed = static_cast<std::uint64_t>(seed);
    sample_still(params, kStill_s, t, y);
    std::array<double, 2> drift_sq{0.0, 0.0};
    for (std::size_t i = 0; i < 6; ++i) {
      const hs::NoiseFit fit = hs::fit_white_and_random_walk(t, y[i]);
      const double q = hs::detect_quantum(y[i]);
      const double white = std::sqrt(fit.white_std * fit.white_std - q * q / 12.0);
      white_err[i].push_back(white / preset_white(params, i) - 1.0);
      drift_err[i].push_back(fit.drift / preset_drift(params, i) - 1.0);
      drift_sq[i / 3] += fit.drift * fit.drift / 3.0;
      covered +=
          fit.drift_low95 <= preset_drift(params, i) && preset_drift(params, i) <= fit.drift_high95;
      EXPECT_NEAR(white_err[i].back(), 0.0, 0.02) << "seed " << seed << " component " << i;
      EXPECT_NEAR(drift_err[i].back(), 0.0, 0.25) << "seed " << seed << " component " << i;
    }
    for (std::size_t k = 0; k < 2; ++k) {
      rms_err[k].push_back(std::sqrt(drift_sq[k]) / preset_drift(params, 3 * k) - 1.0);
      EXPECT_NEAR(rms_err[k].back(), 0.0, 0.15) << "seed " << seed;
    }
  }
  const auto spread = [](const std::vector<double>& e) {
    double mean = 0.0, worst = 0.0, var = 0.0;
    for (double x : e) mean += x / static_cast<double>(e.size());
    for (double x : e) {
      var += (x - mean) * (x - mean);
      worst = std::max(worst, std::abs(x));
    }
    const double sd = e.size() > 1 ? std::sqrt(var / static_cast<double>(e.size() - 1)) : 0.0;
    char buf[96];
    std::snprintf(buf, sizeof buf, "mean %+.2f %%, spread %.2f %%, largest %.2f %%", 100 * mean,
                  100 * sd, 100 * worst);
    return std::string(buf);
  };
  for (std::size_t i = 0; i < 6; ++i)
    std::printf("component %zu over %d seeds: white %s; drift %s\n", i, seeds,
                spread(white_err[i]).c_str(), spread(drift_err[i]).c_str());
  std::printf("rms drift: force %s; torque %s\n", spread(rms_err[0]).c_str(),
              spread(rms_err[1]).c_str());
  std::printf("95 %% drift intervals holding the preset: %d of %d\n", covered, 6 * seeds);
}

// The ideal preset: the reading is the truth, constant: zero noise and drift, no NaN.
TEST(SensorNoise, IdealPresetIsConstant) {
  const std::string path = write_still_trace(hs::sensor_preset("ideal"), 2.0, "ideal.csv");
  const hs::SensorNoiseReport r = hs::estimate_sensor_noise(hs::read_noise_trace(path));
  std::remove(path.c_str());
  const std::string text = hs::format_report(r);
  std::printf("%s", text.c_str());
  for (const auto& c : r.components) {
    EXPECT_TRUE(c.fit.constant) << c.name;
    EXPECT_EQ(c.white_std, 0.0) << c.name;
    EXPECT_EQ(c.fit.drift, 0.0) << c.name;
    EXPECT_EQ(c.fit.drift_high95, 0.0) << c.name;
    EXPECT_EQ(c.quantum, 0.0) << c.name;
  }
  for (const auto& v : r.config) {
    EXPECT_EQ(v.value, 0.0) << v.key;
    EXPECT_FALSE(v.upper_bound) << v.key;
  }
  EXPECT_NE(text.find("0 (constant reading)"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
}

// White noise ten times finer than the resolution: the readings toggle between two grid steps;
// the white noise is reported as below the resolution, bounded by half a step.
TEST(SensorNoise, NoiseBelowTheResolution) {
  hs::SensorParams params = hs::sensor_preset("ideal");
  params.force_noise_std_N = 0.001;
  params.force_quantum_N = 0.01;
  params.force_bias_std_N = 2.0;  // the level falls somewhere between two steps
  params.seed = 3;
  const std::string path = write_still_trace(params, 4.0, "fine.csv");
  const hs::SensorNoiseReport r = hs::estimate_sensor_noise(hs::read_noise_trace(path));
  std::remove(path.c_str());
  std::printf("%s", hs::format_report(r).c_str());
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& c = r.components[i];
    if (c.fit.constant) continue;  // the level can sit far enough from a step never to toggle
    EXPECT_NEAR(c.quantum, 0.01, 1e-12) << c.name;
    EXPECT_FALSE(c.white_resolved) << c.name;
    EXPECT_NEAR(c.white_std, 0.005, 1e-12) << c.name;
  }
  EXPECT_TRUE(r.config[0].upper_bound || r.config[0].value == 0.0);
  EXPECT_LE(r.config[0].value, 0.005);
}

// The fit on its own: white noise without drift gives an upper bound on the drift (not an
// estimate); a random walk with white noise is found with its actual (irregular) time steps.
TEST(SensorNoise, FitWhiteOnlyBoundsTheDrift) {
  hs::SensorModel::NormalStream noise(11, 1);
  std::vector<double> t, y;
  for (int k = 0; k < 20000; ++k) {
    t.push_back(kDt * k);
    y.push_back(5.0 + 0.2 * noise.next());
  }
  const hs::NoiseFit fit = hs::fit_white_and_random_walk(t, y);
  EXPECT_NEAR(fit.white_std, 0.2, 0.2 * 0.02);
  EXPECT_FALSE(fit.drift_resolved);
  EXPECT_EQ(fit.drift_low95, 0.0);
  // The bound: a drift this small hides under the white noise over 40 s (about sigma
  // sqrt(3 dt) / T times a few); well above zero, well below the white noise per sqrt(s).
  EXPECT_GT(fit.drift_high95, 0.0);
  EXPECT_LT(fit.drift_high95, 0.01);
  EXPECT_LT(std::abs(fit.residual_lag1), 0.05);
}

TEST(SensorNoise, FitRandomWalkWithGaps) {
  hs::SensorModel::NormalStream noise(12, 1), walk(12, 2);
  std::vector<double> t, y;
  double level = -3.0, time = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const double step = k % 97 == 0 ? 3 * kDt : kDt;  // every 97th sample two are missing
    time += step;
    level += 0.05 * std::sqrt(step) * walk.next();
    t.push_back(time);
    y.push_back(level + 0.02 * noise.next());
  }
  const hs::NoiseFit fit = hs::fit_white_and_random_walk(t, y);
  EXPECT_NEAR(fit.sample_period_s, kDt, 1e-12);
  EXPECT_NEAR(fit.white_std, 0.02, 0.02 * 0.03);
  EXPECT_TRUE(fit.drift_resolved);
  EXPECT_NEAR(fit.drift, 0.05, 0.05 * 0.15);
  EXPECT_LE(fit.drift_low95, fit.drift);
  EXPECT_GE(fit.drift_high95, fit.drift);
}

TEST(SensorNoise, FitRejectsBadSeries) {
  EXPECT_THROW(hs::fit_white_and_random_walk({0.0, 1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(hs::fit_white_and_random_walk({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}),
               std::invalid_argument);
}

TEST(SensorNoise, DetectQuantum) {
  EXPECT_EQ(hs::detect_quantum({1.0, 1.0, 1.0}), 0.0);
  EXPECT_NEAR(hs::detect_quantum({0.01 * 402, 0.01 * 413, 0.01 * 399, 0.01 * 400}), 0.01, 1e-15);
  EXPECT_NEAR(hs::detect_quantum({-4.13, -4.0200000000000005, -4.26}), 0.01, 1e-12);
  EXPECT_EQ(hs::detect_quantum({0.123456, 0.2345671, 0.3456789, 0.1}), 0.0);
}

// Bad traces and stretches: std::invalid_argument (exit 2 in the CLI) naming the file or the
// option and what was expected.
TEST(SensorNoise, BadInputsNameTheProblem) {
  const std::string path = temp_path("bad.csv");
  const auto estimate = [&](const hs::SensorNoiseOptions& o = {}) {
    return error_of([&] { hs::estimate_sensor_noise(hs::read_noise_trace(path), o); });
  };
  EXPECT_NE(error_of([] {
              hs::read_noise_trace("/nonexistent/trace.csv");
            }).find("cannot read /nonexistent/trace.csv"),
            std::string::npos);

  write_file(path, "time_s,ft_raw_fx_N\n0.002,1\n");
  EXPECT_NE(estimate().find("missing columns ft_raw_fy_N, ft_raw_fz_N"), std::string::npos);

  std::string text = minimal_trace(300);
  text.replace(text.find("\n0.008,") + 7, 0, "abc");  // line 5: its first force cell
  write_file(path, text);
  EXPECT_NE(estimate().find("line 5, column ft_raw_fx_N: got '"), std::string::npos) << estimate();
  EXPECT_NE(estimate().find("expected a finite number"), std::string::npos);

  text = minimal_trace(300);
  text.replace(text.find("\n0.006,"), 7, "\n0.002,");
  write_file(path, text);
  EXPECT_NE(estimate().find("line 4: time_s 0.002 goes back (the row before has 0.004)"),
            std::string::npos)
      << estimate();

  // A repeated time_s (the runner's held clock) is skipped, and said.
  text = minimal_trace(300);
  text.replace(text.find("\n0.006,"), 7, "\n0.004,");
  write_file(path, text);
  const hs::NoiseTrace held = hs::read_noise_trace(path);
  EXPECT_EQ(held.held_rows, 1);
  EXPECT_EQ(held.time_s.size(), 299u);
  const std::size_t second = text.find("\n0.004,", text.find("\n0.004,") + 1);
  EXPECT_EQ(held.wrench[0][1], std::stod(text.substr(second + 7)));  // the last one is kept

  write_file(path, minimal_trace(300));
  hs::SensorNoiseOptions o;
  o.from_s = 0.5;
  o.to_s = 0.2;
  EXPECT_NE(estimate(o).find("--from 0.5 is not below --to 0.2"), std::string::npos);
  o.from_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(estimate(o).find("--from nan: expected a finite time_s"), std::string::npos)
      << estimate(o);
  o.from_s = 2.0;
  o.to_s.reset();
  EXPECT_NE(estimate(o).find("--from 2: outside the trace"), std::string::npos) << estimate(o);
  o.from_s.reset();
  o.to_s = 9.0;
  EXPECT_NE(estimate(o).find("--to 9: outside the trace"), std::string::npos);
  o.from_s = 0.1;
  o.to_s = 0.3;
  EXPECT_NE(estimate(o).find("holds 101 samples; estimating the noise needs at least 200 "
                             "samples (0.4 s at 500 Hz)"),
            std::string::npos)
      << estimate(o);
  o.from_s = 0.0;  // one period before the first row: accepted
  o.to_s = 0.6;
  EXPECT_EQ(estimate(o), "(no error)");

  // The found stretch too short: the message says what was found and what is needed.
  write_file(path, minimal_trace(250));
  EXPECT_NE(estimate().find("the longest still stretch is 0.002-0.5 s (250 samples"),
            std::string::npos)
      << estimate();
  EXPECT_NE(estimate().find("needs at least 200 samples"), std::string::npos);

  // The arm moving in a given stretch.
  write_file(path, minimal_trace(1000, [](int k) { return k > 600 && k < 700; }));
  o.from_s = 0.2;
  o.to_s = 1.8;
  EXPECT_NE(estimate(o).find("the arm is not still in --from 0.2 --to 1.8: the TCP moves at "
                             "0.05 m/s at time_s 1.202 s"),
            std::string::npos)
      << estimate(o);
  EXPECT_NE(estimate(o).find("still stretches, longest first: 0.002-1.2 s, 1.4-2 s"),
            std::string::npos)
      << estimate(o);
  // Without --from/--to it takes the longest still stretch, trimmed, and says so.
  const auto r = hs::estimate_sensor_noise(hs::read_noise_trace(path));
  EXPECT_NEAR(r.from_s, 0.102, 1e-9);
  EXPECT_NEAR(r.to_s, 1.1, 1e-9);
  EXPECT_NE(r.stretch.find("the longest still stretch (0.002-1.2 s"), std::string::npos)
      << r.stretch;
  std::remove(path.c_str());
}
