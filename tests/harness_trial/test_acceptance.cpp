// The paper's acceptance on the run folders of sweeps/acceptance/*.json (the four scenarios with
// the ur5e sensor preset at seeds 1-10), written by the acceptance_run_* tests before these run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot/trace/csv.hpp"

namespace {

struct RunFolder {
  wabench::trace::CsvTable trials;
  nlohmann::json base;  // the resolved trial config the sweep ran

  double value(std::size_t row, const std::string& column) const {
    const std::string& field = trials.rows.at(row).at(trials.column(column));
    return field.empty() ? std::nan("") : std::stod(field);
  }
  std::string text(std::size_t row, const std::string& column) const {
    return trials.rows.at(row).at(trials.column(column));
  }
  // m g / K_z: the sag of an uncompensated payload at the admittance's stiffness.
  double uncompensated_sag_m() const {
    const double m = base.at("scene").at("payload").at("mass_kg").get<double>();
    const double g = base.at("scene").at("gravity_m_per_s2").get<double>();
    const double k = base.at("controller").at("admittance").at("stiffness_N_per_m").at(2);
    return m * g / k;
  }
};

RunFolder load(const std::string& scenario) {
  const std::string dir = std::string(WABENCH_ACCEPTANCE_DIR) + "/" + scenario;
  RunFolder run;
  run.trials = wabench::trace::read_csv(dir + "/trials.csv");
  std::ifstream config(dir + "/config.json");
  run.base = nlohmann::json::parse(config).at("base");
  EXPECT_EQ(run.trials.rows.size(), 10u) << dir;
  EXPECT_EQ(run.trials.dropped_rows, 0) << dir;
  return run;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(Acceptance, RepresentativeCorrectionWithinThePapersErrorAtEverySeed) {
  const RunFolder run = load("paper_representative");
  std::vector<double> errors;
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string seed = run.text(i, "seed");
    EXPECT_EQ(run.text(i, "status"), "ok") << "seed " << seed;
    EXPECT_EQ(run.value(i, "released_on_contact"), 0.0) << "seed " << seed;
    const double e = run.value(i, "correction_command_error_m");
    EXPECT_LE(e, 2.73e-3) << "seed " << seed;  // the paper's hardware figure
    EXPECT_EQ(run.value(i, "balanced"), 1.0) << "seed " << seed;
    // Compensation on: at most 20 % of the uncompensated sag.
    EXPECT_LE(run.value(i, "transport_sag_m"), 0.2 * run.uncompensated_sag_m()) << "seed " << seed;
    errors.push_back(e);
  }
  // The aim is a median of 1 mm; this guards against drifting far from it.
  EXPECT_LE(median(errors), 1.5e-3);
}

// The joint estimate (sweeps/monte_carlo_1000_joint.json's keys) at the same seeds: measured
// median 0.377 mm, largest 0.640 mm; asserted within the paper's 2.73 mm at every seed, at most
// 1 mm each and 0.5 mm at the median.
TEST(Acceptance, JointEstimateCorrectionWithinHalfAMillimetreAtTheMedian) {
  const RunFolder run = load("joint");
  std::vector<double> errors;
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string seed = run.text(i, "seed");
    EXPECT_EQ(run.text(i, "status"), "ok") << "seed " << seed;
    EXPECT_EQ(run.value(i, "balanced"), 1.0) << "seed " << seed;
    const double e = run.value(i, "correction_command_error_m");
    EXPECT_LE(e, 1e-3) << "seed " << seed;
    errors.push_back(e);
  }
  EXPECT_LE(median(errors), 0.5e-3);
}

// The paper's tracking figures (3.5 mm CoM x, 1.2 mm TCP x): the TCP follows the disturbance-free
// admittance, the CoM window's designed excitation included (medians here 1.1 and 0.6 mm).
TEST(Acceptance, RepresentativeTracksWithinThePapersRmse) {
  const RunFolder run = load("paper_representative");
  std::vector<double> com, tcp;
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    com.push_back(run.value(i, "com_x_rmse_m"));
    tcp.push_back(run.value(i, "tcp_x_rmse_m"));
  }
  EXPECT_LE(median(com), 1.5e-3);
  EXPECT_LE(median(tcp), 0.8e-3);
}

TEST(Acceptance, NominalPlacementMissesTheLineByTheOffsetAndTopples) {
  const RunFolder run = load("paper_nominal");
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string seed = run.text(i, "seed");
    EXPECT_EQ(run.text(i, "status"), "ok") << "seed " << seed;
    EXPECT_NEAR(run.value(i, "release_com_to_line_m"), 0.085, 0.003) << "seed " << seed;
    EXPECT_EQ(run.value(i, "balanced"), 0.0) << "seed " << seed;
  }
}

TEST(Acceptance, StackingBalancesEveryLayerWithTheImplementedComNearTheActual) {
  const RunFolder run = load("paper_stacking");
  const int layers = run.base.at("controller").at("placement").at("layers").get<int>();
  ASSERT_EQ(layers, 3);
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string seed = run.text(i, "seed");
    EXPECT_EQ(run.text(i, "status"), "ok") << "seed " << seed;
    EXPECT_EQ(run.value(i, "balanced"), 1.0) << "seed " << seed;
    for (int n = 0; n < layers; ++n) {
      const std::string p = "layer" + std::to_string(n) + "_";
      EXPECT_EQ(run.value(i, p + "balanced"), 1.0) << "seed " << seed << " layer " << n;
      EXPECT_NEAR(run.value(i, p + "implemented_com_x_m"), run.value(i, p + "actual_com_x_m"), 4e-3)
          << "seed " << seed << " layer " << n;
    }
  }
}

// The sagging block meets the bar before its place point; it is released there, the trial ends
// (no timeout) and the block, let go off its place, does not balance.
TEST(Acceptance, WithoutCompensationThePayloadSagsByItsWeightOverTheStiffness) {
  const RunFolder run = load("compensation_off");
  const double expected = run.uncompensated_sag_m();
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string seed = run.text(i, "seed");
    EXPECT_NEAR(run.value(i, "transport_sag_m"), expected, 0.2 * expected) << "seed " << seed;
    EXPECT_EQ(run.text(i, "status"), "ok") << "seed " << seed;
    EXPECT_EQ(run.value(i, "released_on_contact"), 1.0) << "seed " << seed;
    EXPECT_EQ(run.value(i, "balanced"), 0.0) << "seed " << seed;
  }
}

}  // namespace

// The std the controller reports with its CoM estimate is its error's: over 40 seeds the error
// lies within two reported sigma as often as a calibrated Gaussian's (0.954), and the rms error
// (bias included) matches the rms reported std, with the ur5e sensor as configured and with
// one 35x noisier than configured (preset high; the tare windows measure it). Bounds: 40 trials
// give the share a binomial std of 3.3 % and the ratio a relative std of 11 %, so [0.85, 1] and
// [0.75, 1.3] hold a calibrated std while the configured noise alone (the high sensor's x
// ratio 1.97 over 200 seeds) or a white-noise-only std (19-67x too small) fail. The warning
// sensor_noisier_than_configured: in every high trial, in at most 2 of the 40 ur5e ones (1 %
// expected). Measured at these seeds: ur5e within 2 sigma 0.95 / 0.975, ratio 0.90 / 0.89;
// high 0.975 / 0.975, ratio 0.78 / 0.96.
TEST(Acceptance, ReportedComStdIsCalibrated) {
  const std::string dir = std::string(WABENCH_ACCEPTANCE_DIR) + "/com_calibration";
  std::ifstream in(dir + "/summary.json");
  ASSERT_TRUE(in) << dir;
  const auto cells = nlohmann::json::parse(in).at("cells");
  ASSERT_EQ(cells.size(), 2u);
  for (const auto& cell : cells) {
    const std::string preset = cell.at("axes").at("sensor.preset").get<std::string>();
    ASSERT_EQ(cell.at("count").get<int>(), 40) << preset;
    for (const char* axis : {"x", "y"}) {
      const double within = cell.at(std::string("within_2sigma_") + axis).get<double>();
      const double ratio = cell.at(std::string("com_rms_error_over_std_") + axis).get<double>();
      EXPECT_GE(within, 0.85) << preset << " " << axis;
      EXPECT_GT(ratio, 0.75) << preset << " " << axis;
      EXPECT_LT(ratio, 1.3) << preset << " " << axis;
      std::printf("%s %s: within 2 sigma %.3f, rms error / reported std %.3f\n", preset.c_str(),
                  axis, within, ratio);
    }
    const double warned = cell.at("metrics").at("sensor_noisier").at("mean").get<double>();
    if (preset == "high") {
      EXPECT_EQ(warned, 1.0);
    } else {
      EXPECT_LE(warned, 2.0 / 40.0) << preset;
    }
  }
}

// sweeps/acceptance/slip.json: pad friction {0.8, 0.40, 0.34} x slip handling {none, level}, 5
// seeds per cell. Measured on its seeds: one slip verdict of 10 at 0.8 (a false alarm; 3 in 370
// sticking trials overall); at 0.40 (creep 9-11 deg) the verdict in 5 of 10 and levelling
// balanced 4 of 5 against 0 of 5; at 0.34 every trial stopped as payload_slipping. The 20-seed
// figures are sweeps/slip.json's, in docs/slip.md.
TEST(Acceptance, SlipIsSeenAndHandled) {
  const std::string dir = std::string(WABENCH_ACCEPTANCE_DIR) + "/slip";
  RunFolder run;
  run.trials = wabench::trace::read_csv(dir + "/trials.csv");
  ASSERT_EQ(run.trials.rows.size(), 30u) << dir;
  struct Cell {
    int n = 0, detected = 0, balanced = 0, slipping = 0, force_limit = 0;
  };
  std::map<std::string, Cell> cells;
  for (std::size_t i = 0; i < run.trials.rows.size(); ++i) {
    const std::string key =
        run.text(i, "scene.pad_friction") + "/" + run.text(i, "controller.slip.handling");
    Cell& c = cells[key];
    ++c.n;
    c.detected += run.value(i, "slip_detected") == 1.0;
    c.balanced += run.value(i, "balanced") == 1.0;
    c.slipping += run.text(i, "status") == "payload_slipping";
    c.force_limit += run.text(i, "status").find("force_limit") != std::string::npos;
  }
  for (const auto& [key, c] : cells) {
    std::printf("%-12s n %d detected %d balanced %d payload_slipping %d\n", key.c_str(), c.n,
                c.detected, c.balanced, c.slipping);
    EXPECT_EQ(c.force_limit, 0) << key;
  }
  const Cell& stick_none = cells["0.8/\"none\""];
  const Cell& stick_level = cells["0.8/\"level\""];
  ASSERT_EQ(stick_none.n + stick_level.n, 10);
  // A grasp that sticks: about 1 % false alarms (3 in 370): at most one here.
  EXPECT_LE(stick_none.detected + stick_level.detected, 1);
  EXPECT_EQ(stick_none.balanced + stick_level.balanced, 10);
  const Cell& creep_none = cells["0.4/\"none\""];
  const Cell& creep_level = cells["0.4/\"level\""];
  ASSERT_EQ(creep_none.n + creep_level.n, 10);
  EXPECT_GE(creep_none.detected + creep_level.detected, 4);
  EXPECT_GE(creep_level.balanced, 4);
  EXPECT_LE(creep_none.balanced, 1);
  const Cell& gross_none = cells["0.34/\"none\""];
  const Cell& gross_level = cells["0.34/\"level\""];
  ASSERT_EQ(gross_none.n + gross_level.n, 10);
  EXPECT_EQ(gross_none.slipping + gross_level.slipping, 10);
}
