// What a tare after the fingers close would take from the payload: the closed pads carry part of
// the block's weight while it still rests on the table, so a tare there would remove that share
// as bias and the mass would come out low by it. Measured on the wrist's noise-free wrench.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "harness/trial/trial.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"

namespace hs = wabench::harness;

namespace {

// The sensor's z force (the tool points down) at the end of the tare window, the end of the grasp
// and the end of the load check: the pads' share is (grasp - tare) / (lifted - tare).
double closed_pads_share(double mass_kg) {
  nlohmann::json config =
      wabench::config::read_json_file(WABENCH_SWEEPS_DIR "/paper_representative.json");
  config["sensor"] = {{"preset", "ideal"}};
  config["scene"]["payload"]["mass_kg"] = mass_kg;
  config["trial"]["max_time_s"] = 12.0;  // past the load check
  const hs::TrialConfig tc = hs::trial_config_from_json(hs::resolve_trial_config(config));
  const std::string path = testing::TempDir() + "grasp_tare_" + std::to_string(::getpid()) + ".csv";
  hs::run_trial(tc, path);
  const auto table = wabench::trace::read_csv(path);
  std::remove(path.c_str());
  const std::size_t phase = table.column("phase"), fz = table.column("true_wrench_fz_N");
  double tare = NAN, grasp = NAN, lifted = NAN;
  for (const auto& row : table.rows) {
    if (row[phase] == "tare") tare = std::stod(row[fz]);
    if (row[phase] == "grasp") grasp = std::stod(row[fz]);
    if (row[phase] == "load_check") lifted = std::stod(row[fz]);
  }
  return (grasp - tare) / (lifted - tare);
}

}  // namespace

// Measured: 0.415 of the weight at 0.4 kg, 0.266 at 1 kg, 0.279 at 2 kg. A tare there would
// make the mass 0.17-0.56 kg low, against the 14 g std of the drift since the tare before the
// grasp: that tare stays before the fingers close (docs/estimation.md).
TEST(GraspTare, TheClosedPadsCarryAQuarterToTwoFifthsOfTheWeightOnTheTable) {
  for (const double mass_kg : {0.4, 1.0, 2.0}) {
    const double share = closed_pads_share(mass_kg);
    std::printf("%.1f kg: the closed pads carry %.3f of the weight\n", mass_kg, share);
    EXPECT_GT(share, 0.2) << mass_kg << " kg";
    EXPECT_LT(share, 0.5) << mass_kg << " kg";
  }
}
