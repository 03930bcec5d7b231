// Recorded runs on simulated traces (the shipped scenarios' run folders): the metrics of a trace
// are the trial's, the scene stands in for the truth within the grasp's physics, a replay is bit
// for bit and names the first cycle a changed input alters, a variant differs, and the twin
// comparison passes a run against itself and fails a changed one naming the row.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "harness/hardware/robot_run.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness {
namespace {

const std::string kScenarios = WABENCH_SCENARIOS_DIR;

std::string folder(const std::string& scenario) {
  return kScenarios + "/" + scenario;
}

// A changed copy of a trace, written where the readers read files.
std::string write_table(const trace::CsvTable& t, const std::string& name) {
  const std::string path = testing::TempDir() + name + ".csv";
  std::ofstream out(path);
  out << trace::join_csv_line(t.header) << "\n";
  for (const auto& row : t.rows) out << trace::join_csv_line(row) << "\n";
  return path;
}

// The outcome columns come from the physics after settling, which a trace does not hold.
bool outcome_column(const std::string& name) {
  return name == "balanced" || name == "placed_com_to_line_m" ||
         (name.rfind("layer", 0) == 0 && name.find("_balanced") != std::string::npos);
}

class ScenarioRun : public ::testing::TestWithParam<const char*> {};

TEST_P(ScenarioRun, MetricsOfTheTraceAreTheTrialsMetrics) {
  const std::string dir = folder(GetParam());
  const RecordedRun run = read_recorded_run(dir);
  const TrialConfig config = trial_config_from_json(run.config);
  trace::TraceReader reader(run.trace_path);
  const TrialResult r = metrics_from_trace(reader, config, {});
  const trace::CsvTable trials = trace::read_csv(dir + "/trials.csv");
  ASSERT_EQ(trials.rows.size(), 1u);
  EXPECT_EQ(r.status, trials.rows[0][trials.column("status")]);
  std::vector<double> values = metric_values(r.metrics);
  const auto lv = layer_metric_values(r.layers, config.controller.placement.layers);
  values.insert(values.end(), lv.begin(), lv.end());
  std::vector<std::string> names = metric_names();
  for (auto& n : layer_metric_names(config.controller.placement.layers)) names.push_back(n);
  ASSERT_EQ(values.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string text;
    trace::append_double(text, values[i]);
    if (outcome_column(names[i])) {
      EXPECT_EQ(text, "") << names[i] << ": no verdict without --observed";
      continue;
    }
    EXPECT_EQ(text, trials.rows[0][trials.column(names[i])]) << names[i];
  }
}

TEST_P(ScenarioRun, ObservedVerdictFillsTheOutcome) {
  const std::string dir = folder(GetParam());
  const RecordedRun run = read_recorded_run(dir);
  const TrialConfig config = trial_config_from_json(run.config);
  const auto metrics = [&](const std::vector<Observation>& observed) {
    trace::TraceReader reader(run.trace_path);
    return metrics_from_trace(reader, config, observed);
  };
  std::vector<Observation> observed;
  for (int n = 0; n < config.controller.placement.layers; ++n) observed.push_back({n, true});
  const TrialResult all = metrics(observed);
  EXPECT_EQ(all.metrics.balanced, 1.0);
  EXPECT_EQ(all.metrics.placed_com_to_line_m, all.metrics.release_com_to_line_m);
  observed.back().balanced = false;
  EXPECT_EQ(metrics(observed).metrics.balanced, 0.0);
  EXPECT_THROW(metrics({{config.controller.placement.layers, true}}), config::ConfigError);
}

// The scene's truth (the block where the scene rests it, gripped where the TCP was when the
// fingers closed) against the simulation's over the CoM window and transport: within 1.5 mm
// horizontally (measured 0.49 mm representative, 1.27 mm stacking: the closing pads push the
// block across the table before they hold it), within 0.05 mm vertically (measured 0.010 and
// 0.007 mm).
TEST_P(ScenarioRun, SceneTruthAgreesWithTheSimulation) {
  const std::string dir = folder(GetParam());
  const RecordedRun run = read_recorded_run(dir);
  const TrialConfig config = trial_config_from_json(run.config);
  trace::TraceReader reader(run.trace_path);
  double worst_xy = 0.0, worst_z = 0.0;
  long compared = 0;
  SceneTruth scene_truth(config);
  while (reader.next()) {
    const auto out = reader.output();
    const auto in = reader.input();
    const auto scene = scene_truth.next(in, out.diag);
    const auto phase = out.diag.phase;
    if (phase != controller::Phase::kComWindow && phase != controller::Phase::kToMeasurement &&
        phase != controller::Phase::kPrePlace)
      continue;
    const auto sim = *reader.truth();
    const Eigen::Vector3d d = scene.com_from_tcp_base_m - sim.com_from_tcp_base_m;
    worst_xy = std::max(worst_xy, d.head<2>().norm());
    worst_z = std::max(worst_z, std::abs(d.z()));
    EXPECT_EQ(scene.payload_mass_kg, sim.payload_mass_kg);
    EXPECT_TRUE(scene.payload_held);
    ++compared;
  }
  ASSERT_GT(compared, 1000);
  std::printf("scene truth vs simulation: %.3f mm horizontal, %.3f mm vertical\n", 1e3 * worst_xy,
              1e3 * worst_z);
  EXPECT_LE(worst_xy, 1.5e-3);
  EXPECT_LE(worst_z, 5e-5);
}

TEST_P(ScenarioRun, ReplayIsBitForBit) {
  const ReplayResult r = replay_run_folder(folder(GetParam()), {}, "");
  EXPECT_FALSE(r.variant);
  EXPECT_FALSE(r.difference.has_value())
      << "cycle " << r.difference->cycle << " column " << r.difference->column << ": recorded "
      << r.difference->recorded << ", replayed " << r.difference->replayed;
  EXPECT_GT(r.cycles, 5000);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ScenarioRun,
                         ::testing::Values("paper_representative", "paper_stacking"));

TEST(Replay, NamesTheFirstCycleAChangedInputAlters) {
  const RecordedRun run = read_recorded_run(folder("paper_representative"));
  trace::CsvTable changed = trace::read_csv(run.trace_path);
  const std::size_t row = 4000;
  const std::size_t fz = changed.column("ft_raw_fz_N");
  std::string text;
  trace::append_double(text, std::stod(changed.rows[row][fz]) + 0.5);
  changed.rows[row][fz] = text;
  const ReplayResult r = replay_trace(write_table(changed, "changed"), run.config, {}, "", false);
  ASSERT_TRUE(r.difference.has_value());
  EXPECT_EQ(r.difference->cycle, static_cast<long>(row));
  // In file order the commands come first of what the input reaches.
  EXPECT_EQ(r.difference->column.rfind("cmd_", 0), 0u) << r.difference->column;
  EXPECT_EQ(r.cycles, static_cast<long>(row) + 1) << "an unchanged replay stops at the difference";
}

// Bit for bit means the same doubles: a trace whose numbers another version wrote in another
// form (17 digits, fixed notation) still replays, while one changed bit is named.
TEST(Replay, ComparesNumbersNotTheirText) {
  const RecordedRun run = read_recorded_run(folder("paper_representative"));
  trace::CsvTable rewritten = trace::read_csv(run.trace_path);
  const std::size_t vz = rewritten.column("cmd_vz_m_per_s");
  const std::size_t fz = rewritten.column("ft_raw_fz_N");
  long changed_text = 0;
  for (auto& row : rewritten.rows) {
    for (const std::size_t c : {vz, fz}) {
      if (row[c].empty()) continue;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", std::stod(row[c]));
      changed_text += row[c] != buf;
      row[c] = buf;
    }
  }
  ASSERT_GT(changed_text, 1000);
  EXPECT_FALSE(replay_trace(write_table(rewritten, "rewritten"), run.config, {}, "", false)
                   .difference.has_value());
  const std::size_t row = 3000;
  std::string text;
  trace::append_double(text, std::nextafter(std::stod(rewritten.rows[row][vz]), 1.0));
  rewritten.rows[row][vz] = text;
  const ReplayResult r =
      replay_trace(write_table(rewritten, "rewritten_bit"), run.config, {}, "", false);
  ASSERT_TRUE(r.difference.has_value());
  EXPECT_EQ(r.difference->cycle, static_cast<long>(row));
  EXPECT_EQ(r.difference->column, "cmd_vz_m_per_s");
}

TEST(Replay, VariantIsOpenLoopFromItsFirstChangedCommand) {
  const std::string dir = folder("paper_representative");
  const RecordedRun run = read_recorded_run(dir);
  const ReplayResult same = replay_trace(run.trace_path, run.config, {}, "", true);
  const std::string plain_trace = testing::TempDir() + "plain_replay.csv";
  const ReplayResult plain = replay_trace(
      run.trace_path, run.config, {parse_replay_setting("controller.com.remove_force_drift=false")},
      plain_trace, true);
  EXPECT_TRUE(plain.variant);
  ASSERT_TRUE(plain.difference.has_value());
  EXPECT_EQ(plain.difference->column.rfind("cmd_", 0), 0u) << plain.difference->column;
  EXPECT_EQ(plain.config.at("controller").at("com").at("remove_force_drift"), false);
  // The paper's plain least squares estimates another CoM from the same recorded wrenches.
  EXPECT_NE(plain.metrics.metrics.com_error_x_m, same.metrics.metrics.com_error_x_m);
  EXPECT_EQ(plain.metrics.metrics.mass_error_kg, same.metrics.metrics.mass_error_kg);
  EXPECT_EQ(plain.cycles, same.cycles);
  EXPECT_EQ(trace::read_csv(plain_trace).rows.size(), static_cast<std::size_t>(same.cycles));
  EXPECT_EQ(trace::read_csv(run.trace_path).rows.size(), static_cast<std::size_t>(same.cycles));
}

TEST(Replay, SettingsAreControllerParametersOnly) {
  EXPECT_THROW(parse_replay_setting("scene.payload.mass_kg=2"), config::ConfigError);
  EXPECT_THROW(parse_replay_setting("controller.com.remove_force_drift"), config::ConfigError);
  const auto s = parse_replay_setting("controller.com.window_s=1.5");
  EXPECT_EQ(s.value, 1.5);
  const RecordedRun run = read_recorded_run(folder("paper_representative"));
  EXPECT_THROW(replay_config(run.config, {parse_replay_setting("controller.com.no_such=1")}),
               config::ConfigError);
  EXPECT_THROW(replay_config(run.config, {parse_replay_setting("controller.com.window_s=-1")}),
               config::ConfigError);
}

TEST(Twin, ARunAgainstItselfPassesEveryRow) {
  const std::string dir = folder("paper_representative");
  const RecordedRun run = read_recorded_run(dir);
  const TrialConfig config = trial_config_from_json(run.config);
  trace::TraceReader reader(run.trace_path);
  const TrialResult m = metrics_from_trace(reader, config, {});
  const TwinReport r =
      compare_with_twin(run.trace_path, m, run.trace_path, m, config.twin.tolerances);
  EXPECT_TRUE(r.passed()) << format_twin_table(r);
  EXPECT_GT(r.rows.size(), 60u);
}

// A force added in the carrying phases, beyond twin.tolerances.force_mean_N: the mean rows of
// exactly those phases fail.
TEST(Twin, ADifferentForceFailsItsPhasesRows) {
  const std::string dir = folder("paper_representative");
  const RecordedRun run = read_recorded_run(dir);
  const TrialConfig config = trial_config_from_json(run.config);
  trace::TraceReader reader(run.trace_path);
  const TrialResult m = metrics_from_trace(reader, config, {});
  trace::CsvTable heavier = trace::read_csv(run.trace_path);
  const std::size_t fz = heavier.column("f_z_N"), phase = heavier.column("phase");
  const double extra = 1.5 * config.twin.tolerances.force_mean_N;
  for (auto& row : heavier.rows)
    if (row[phase] == "transport" || row[phase] == "pre_place" || row[phase] == "to_measurement")
      row[fz] = std::to_string(std::stod(row[fz]) - extra);
  const TwinReport r = compare_with_twin(write_table(heavier, "heavier"), m, run.trace_path, m,
                                         config.twin.tolerances);
  EXPECT_FALSE(r.passed());
  for (const auto& row : r.rows) {
    const bool changed = row.name.rfind("pre_place@0 force mean", 0) == 0 ||
                         row.name.rfind("to_measurement@0 force mean", 0) == 0;
    if (row.name.find("force mean") != std::string::npos) {
      EXPECT_EQ(row.pass, !changed) << row.name;
    }
  }
}

TEST(Twin, LatencyIsTheMedianRoundTripLessOne) {
  CommandLatency latency;
  EXPECT_EQ(latency.cycles(), -1);
  // Counter k leaves after row k - 1 and is echoed 3 rows later: a round trip of 3 cycles.
  for (int j = 0; j < 100; ++j)
    latency.add(static_cast<std::size_t>(j), "approach", std::to_string(std::max(0, j - 2)));
  EXPECT_EQ(latency.cycles(), 2);
  // Rows without an echo (a simulated trace) and the done phase count for nothing.
  latency.add(100, "approach", "");
  latency.add(101, "done", "1");
  EXPECT_EQ(latency.cycles(), 2);
  EXPECT_EQ(command_latency_from_trace(folder("paper_representative") + "/trace.csv"), -1);
}

TEST(Observation, ParsesLayerAndVerdict) {
  EXPECT_EQ(parse_observation("0=balanced").balanced, true);
  EXPECT_EQ(parse_observation("2=toppled").layer, 2);
  EXPECT_THROW(parse_observation("0=fell"), config::ConfigError);
  EXPECT_THROW(parse_observation("x=balanced"), config::ConfigError);
  EXPECT_THROW(parse_observation("-1=balanced"), config::ConfigError);
  EXPECT_THROW(parse_observation("balanced"), config::ConfigError);
}

// A copy of the representative scenario's folder posing as a robot run, for metrics in place.
std::string robot_copy(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(folder("paper_representative"), dir, fs::copy_options::recursive);
  nlohmann::json manifest = config::read_json_file((dir / "manifest.json").string());
  manifest["kind"] = "robot";
  std::ofstream((dir / "manifest.json").string()) << manifest.dump(2);
  return dir.string();
}

TEST(Metrics, KeepsTheRecordedObservationsAndNamesOneItReplaces) {
  const std::string dir = robot_copy("observations");
  complete_run_folder(dir, {parse_observation("0=balanced")});
  CompletionNotes notes;
  complete_run_folder(dir, {}, &notes);  // nothing new: the recorded verdict stays
  EXPECT_TRUE(notes.replaced.empty());
  nlohmann::json manifest = config::read_json_file(dir + "/manifest.json");
  EXPECT_EQ(manifest.at("observed"), nlohmann::json({{"0", "balanced"}}));
  const trace::CsvTable trials = trace::read_csv(dir + "/trials.csv");
  EXPECT_EQ(trials.rows.at(0).at(trials.column("balanced")), "1");
  complete_run_folder(dir, {parse_observation("0=toppled")}, &notes);
  ASSERT_EQ(notes.replaced.size(), 1u);
  EXPECT_EQ(notes.replaced[0], "layer 0: balanced replaced by toppled");
  manifest = config::read_json_file(dir + "/manifest.json");
  EXPECT_EQ(manifest.at("observed"), nlohmann::json({{"0", "toppled"}}));
  EXPECT_EQ(notes.gaps.count, 0);  // a simulated trace has none
  std::filesystem::remove_all(dir);
}

// Two replays into one --out at once: the folder is claimed (created and locked) before the
// replay, so exactly one succeeds and the other is refused.
TEST(Replay, TwoWritersToOneFolderCannotBothSucceed) {
  namespace fs = std::filesystem;
  const std::string out = testing::TempDir() + "replay_race_" + std::to_string(::getpid());
  fs::remove_all(out);
  std::atomic<int> succeeded{0}, refused{0};
  const auto replay = [&] {
    try {
      replay_run_folder(folder("paper_representative"), {}, out);
      ++succeeded;
    } catch (const std::invalid_argument&) {
      ++refused;
    }
  };
  std::thread a(replay), b(replay);
  a.join();
  b.join();
  EXPECT_EQ(succeeded.load(), 1);
  EXPECT_EQ(refused.load(), 1);
  fs::remove_all(out);
}

}  // namespace
}  // namespace wabench::harness
