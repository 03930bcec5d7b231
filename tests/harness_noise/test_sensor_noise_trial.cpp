// wabench sensor-noise on a simulated trial: the representative trial (ur5e sensor preset) run by
// the trial runner `wabench run` uses, its trace read back and restricted with --from/--to to the
// start-up tare window, the half second the controller holds the arm still to tare.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "harness/noise/sensor_noise.hpp"
#include "harness/trial/trial.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"

namespace hs = wabench::harness;

// The window has 249 samples. The first two carry the sensor's reading from before the physics'
// first step (zero wrench: the first sample, then its one-sample latency copy), so the stretch
// starts at the third. With about 247 samples the white std has a standard error of 4.6 %
// (printed by the command); over seeds 1-20 the largest error of a component was 12 % (fy,
// seed 16), so 20 % per component; their rms over three axes (the config value) within 10 %
// (largest error over those seeds 7 %).
// The drift is not asserted: half a second resolves it only loosely, or bounds it.
TEST(SensorNoiseTrial, WhiteNoiseInTheStartupTare) {
  nlohmann::json config =
      wabench::config::read_json_file(WABENCH_SWEEPS_DIR "/paper_representative.json");
  config["trial"]["max_time_s"] = 1.0;  // the tare and the start of the move suffice
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    config["trial"]["seed"] = seed;
    const hs::TrialConfig tc = hs::trial_config_from_json(hs::resolve_trial_config(config));
    const std::string path = testing::TempDir() + "sensor_noise_trial_" +
                             std::to_string(::getpid()) + "_" + std::to_string(seed) + ".csv";
    hs::run_trial(tc, path);

    // The tare window from the trace's phase column.
    const auto table = wabench::trace::read_csv(path);
    const std::size_t phase = table.column("phase"), time = table.column("time_s");
    std::vector<double> tare;
    for (const auto& row : table.rows)
      if (row[phase] == "startup_tare") tare.push_back(std::stod(row[time]));
    ASSERT_GE(tare.size(), 240u);

    hs::SensorNoiseOptions options;
    options.from_s = tare[2];
    options.to_s = tare.back();
    const hs::SensorNoiseReport r = hs::estimate_sensor_noise(hs::read_noise_trace(path), options);
    std::remove(path.c_str());
    std::printf("%s", hs::format_report(r).c_str());
    EXPECT_EQ(r.samples, tare.size() - 2);
    for (std::size_t i = 0; i < 6; ++i) {
      const auto& c = r.components[i];
      const double preset = i < 3 ? tc.sensor.force_noise_std_N : tc.sensor.torque_noise_std_Nm;
      EXPECT_TRUE(c.white_resolved) << c.name;
      EXPECT_NEAR(c.white_std / preset, 1.0, 0.20) << c.name;
      EXPECT_LT(c.fit.max_residual, 6.0) << c.name << ": a jump inside the tare window";
    }
    EXPECT_NEAR(r.config[0].value / tc.sensor.force_noise_std_N, 1.0, 0.10);
    EXPECT_NEAR(r.config[1].value / tc.sensor.torque_noise_std_Nm, 1.0, 0.10);
  }
}
