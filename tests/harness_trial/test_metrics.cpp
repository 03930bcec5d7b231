// Trial metrics on whole tasks against the rigid-body plant, where the truth is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "harness/rigid_plant/rigid_plant.hpp"
#include "harness/trial/metrics.hpp"

namespace ctl = wabench::controller;
namespace hs = wabench::harness;

namespace {

hs::TrialMetricsRow run(ctl::ControllerParams params, const ctl::Vec3& r_true) {
  hs::RigidPlantParams plant;
  plant.payload_com_from_tcp_base_m = r_true;
  plant.start_tcp_base_m = params.task.waypoints.start_m;
  params.tool.mass_kg = plant.tool_mass_kg;
  params.tool.com_sensor_m = plant.tool_com_sensor_m;
  params.tool.tcp_offset_m = plant.tcp_offset_m;
  ctl::WrenchAwareController controller(params);
  hs::RigidPlant world(plant);
  hs::TrialMetrics metrics(params, params.task.waypoints.place_m.x());
  ctl::ControllerOutput out;
  for (int k = 0; k < 100000; ++k) {
    const auto status = controller.step(world.sense(), 0.002, out);
    wabench::trace::TraceTruth truth;
    truth.payload_mass_kg = plant.payload_mass_kg;
    truth.com_from_tcp_base_m = r_true;
    truth.payload_com_base_m = world.payload_com_base();
    truth.payload_held = world.payload_attached();
    metrics.add(out, world.tcp_position(), truth);
    if (status != ctl::StepStatus::kOk) break;
    world.apply(out, 0.002);
  }
  EXPECT_EQ(out.diag.phase, ctl::Phase::kDone);
  // The rigid plant has no support: call a layer balanced when its CoM was released over the line.
  for (int n = 0; n < params.placement.layers; ++n) {
    const auto& l = metrics.layers()[static_cast<std::size_t>(n)];
    metrics.set_outcome(n, l.release_com_to_line_m < 0.005, params.task.waypoints.place_m.x());
  }
  return metrics.finish();
}

}  // namespace

TEST(TrialMetrics, CorrectedPlacementOnARigidPlant) {
  const auto m = run(ctl::ControllerParams{}, ctl::Vec3(-0.085, 0.003, 0.0));
  EXPECT_NEAR(m.mass_error_kg, 0.0, 1e-3);
  EXPECT_LT(std::abs(m.com_error_x_m), 5e-4);
  EXPECT_LT(m.com_error_norm_m, 5e-4);
  EXPECT_NEAR(m.correction_command_error_m, m.com_error_norm_m, 1e-12);  // eq. 17 is exact
  EXPECT_LT(m.execution_error_m, ctl::TaskParams{}.fine_tolerance_m);
  EXPECT_LE(m.release_error_m, m.correction_command_error_m + m.execution_error_m + 1e-12);
  EXPECT_LT(m.release_com_to_line_m, 0.0015);
  EXPECT_EQ(m.balanced, 1.0);
  EXPECT_TRUE(std::isfinite(m.com_x_rmse_m));
  EXPECT_TRUE(std::isfinite(m.tcp_x_rmse_m));
  EXPECT_GT(m.duration_s, 10.0);
}

// Under the CoM window's excitation r_z is observable: its estimate, std and error are reported;
// without an excitation (rank 2 along gravity) they are empty, not a zero estimate.
TEST(TrialMetrics, RzIsReportedWhereTheExcitationMakesItObservable) {
  const ctl::Vec3 r(-0.085, 0.0, -0.02);
  const auto excited = run(ctl::ControllerParams{}, r);
  EXPECT_NEAR(excited.com_estimate_z_m, r.z(), 2e-3);
  EXPECT_NEAR(excited.com_error_z_m, excited.com_estimate_z_m - r.z(), 1e-15);
  EXPECT_GT(excited.com_std_z_m, 0.0);
  EXPECT_NEAR(excited.com_z_score_z, excited.com_error_z_m / excited.com_std_z_m, 1e-12);
  EXPECT_NEAR(excited.com_window_s, ctl::ComParams{}.window_s, 0.01);
  ctl::ControllerParams plain;
  plain.com.excitation_accel_m_per_s2 = 0.0;
  plain.slip.creep_check = ctl::CreepCheck::kTransport;
  const auto unexcited = run(plain, r);
  EXPECT_TRUE(std::isnan(unexcited.com_estimate_z_m));
  EXPECT_TRUE(std::isnan(unexcited.com_std_z_m));
  EXPECT_TRUE(std::isnan(unexcited.com_error_z_m));
  EXPECT_TRUE(std::isnan(unexcited.com_z_score_z));
  EXPECT_TRUE(std::isfinite(unexcited.com_std_x_m));
}

TEST(TrialMetrics, NominalPlacementMissesByTheOffset) {
  ctl::ControllerParams params;
  params.placement.correction = false;
  const auto m = run(params, ctl::Vec3(-0.085, 0.0, 0.0));
  EXPECT_NEAR(m.release_com_to_line_m, 0.085, 0.0015);
  EXPECT_NEAR(m.correction_command_error_m, 0.085, 1e-3);  // vs the ideal corrected point
  EXPECT_EQ(m.balanced, 0.0);
  EXPECT_TRUE(std::isnan(m.placed_com_to_line_m));
}

TEST(TrialMetrics, CompensationOffSagsByWeightOverStiffness) {
  ctl::ControllerParams params;
  params.mass.compensation = false;
  const auto off = run(params, ctl::Vec3(-0.085, 0.0, 0.0));
  EXPECT_NEAR(off.transport_sag_m, 9.81 / 300.0, 0.2 * 9.81 / 300.0);
  const auto on = run(ctl::ControllerParams{}, ctl::Vec3(-0.085, 0.0, 0.0));
  EXPECT_LT(on.transport_sag_m, 0.2 * 9.81 / 300.0);
}

TEST(TrialMetrics, StackingReportsEveryLayer) {
  ctl::ControllerParams params;
  params.placement.layers = 3;
  hs::TrialMetricsRow m = run(params, ctl::Vec3(-0.057, 0.0, 0.0));
  EXPECT_EQ(m.balanced, 1.0);
  EXPECT_EQ(hs::metric_names().size(), hs::metric_values(m).size());
}

// Names and values come from one field list: the value of each member lands under its name.
TEST(TrialMetrics, NamesAndValuesComeFromOneFieldList) {
  hs::TrialMetricsRow row;
  double k = 0.0;
  auto number = [&k](const char*, double& value) { value = k++; };
  visit(number, row);
  const auto& names = hs::metric_names();
  const auto values = hs::metric_values(row);
  ASSERT_EQ(names.size(), values.size());
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], static_cast<double>(i));
  EXPECT_EQ(names.front(), "mass_error_kg");
  EXPECT_EQ(values.front(), row.mass_error_kg);
  EXPECT_EQ(names.back(), "duration_s");
  EXPECT_EQ(values.back(), row.duration_s);
}

TEST(TrialMetrics, EveryMetricIsDocumentedInResultsReadme) {
  std::ifstream in(WABENCH_RESULTS_DIR "/README.md");
  ASSERT_TRUE(in) << "results/README.md missing";
  std::ostringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string table = doc.substr(doc.find("## Metrics"));
  std::string missing;
  for (const auto& name : hs::metric_names())
    if (table.find("| `" + name + "`") == std::string::npos &&
        table.find(", `" + name + "`") == std::string::npos)
      missing += name + "\n";
  EXPECT_TRUE(missing.empty()) << "add to results/README.md's metrics table:\n" << missing;
}
