// Sweeps over real trial configs: every path a trial config accepts is an axis or refused with
// the reason, a sensor preset axis keeps the base's explicit sensor keys, and what config.json
// stores reads back to the same trials.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/sweep/sweep_runner.hpp"
#include "harness/sweep/sweep_spec.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/trace/csv.hpp"

namespace hs = wabench::harness;
namespace cfg = wabench::config;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// What wabench sweeps with.
hs::SweepTarget trial_target() {
  const auto& paths = hs::trial_config_paths();
  return {hs::resolve_trial_config, paths.presets, paths.refused, paths.missing_hints};
}

hs::SweepSpec parse(const json& sweep) {
  return hs::parse_sweep(sweep, ".", trial_target());
}

hs::SweepSpec parse_text(const std::string& text) {
  return parse(json::parse(text));
}

std::string error_of(const std::string& text) {
  try {
    parse_text(text);
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

// A sweep of `base` with one grid axis over path.
std::string axis_error(const std::string& base, const std::string& path, const std::string& value) {
  return error_of(R"({"base": )" + base + R"(, "axes": [{"path": ")" + path + R"(", "values": [)" +
                  value + "]}]}");
}

// The sensor section a trial config with this sensor section resolves to.
json resolved_sensor(const std::string& sensor) {
  return hs::resolve_trial_config(json::parse(R"({"sensor": )" + sensor + "}")).at("sensor");
}

// Every leaf (number, bool, string, null) of a resolved config with its path.
void leaves(const json& j, const std::string& path,
            std::vector<std::pair<std::string, json>>& out) {
  if (j.is_object()) {
    for (const auto& item : j.items())
      leaves(item.value(), path.empty() ? item.key() : path + "." + item.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      leaves(j[i], path + "[" + std::to_string(i) + "]", out);
  } else {
    out.emplace_back(path, j);
  }
}

}  // namespace

TEST(SweepTrialPaths, PresetAxisKeepsTheBaseSensorOverrides) {
  const auto spec = parse_text(R"({
    "base": {"sensor": {"preset": "ur5e", "force_noise_std_N": 0.2}},
    "axes": [{"path": "sensor.preset", "values": ["ideal", "high"]}],
    "trials_per_cell": 2, "master_seed": 3})");
  ASSERT_EQ(spec.cell_count(), 2);
  const char* const presets[] = {"ideal", "high"};
  for (long k = 0; k < spec.trial_count(); ++k) {
    const auto plan = hs::plan_trial(spec, k);
    const std::string preset = presets[plan.cell];
    EXPECT_EQ(plan.axis_values.at(0), preset);
    // The swept preset with the base's override on top, as a trial config naming both reads.
    EXPECT_EQ(plan.config.at("sensor"),
              resolved_sensor(R"({"preset": ")" + preset + R"(", "force_noise_std_N": 0.2})"));
    EXPECT_EQ(plan.config.at("sensor").at("force_noise_std_N"), 0.2);
    // Everything else is the base's, resolved.
    json rest = plan.config;
    json base = spec.base;
    rest.erase("sensor");
    base.erase("sensor");
    EXPECT_EQ(rest, base);
  }
  // The presets' own fields differ where they should: ideal has no torque noise, high 0.2 N m.
  EXPECT_EQ(hs::plan_trial(spec, 0).config.at("sensor").at("torque_noise_std_Nm"), 0.0);
  EXPECT_EQ(hs::plan_trial(spec, 2).config.at("sensor").at("torque_noise_std_Nm"), 0.2);
  EXPECT_EQ(hs::plan_trial(spec, 0).config.at("sensor").at("latency_samples"), 0);
}

TEST(SweepTrialPaths, SensorAxesApplyOverEverySweptPreset) {
  const auto spec = parse_text(R"({
    "base": {"sensor": {"force_noise_std_N": 0.2}},
    "axes": [{"path": "sensor.preset", "values": ["ideal", "high"]},
             {"path": "sensor.torque_noise_std_Nm", "values": [0.01, 0.03]}]})");
  ASSERT_EQ(spec.trial_count(), 4);
  for (long k = 0; k < 4; ++k) {
    const auto plan = hs::plan_trial(spec, k);
    json sensor = json::object();
    sensor["preset"] = plan.axis_values[0];
    sensor["force_noise_std_N"] = 0.2;
    sensor["torque_noise_std_Nm"] = plan.axis_values[1];
    const json expected = resolved_sensor(sensor.dump());
    EXPECT_EQ(plan.config.at("sensor"), expected) << "trial " << k;
  }
  // A base without a sensor section: the presets as they are.
  const auto bare =
      parse_text(R"({"base": {}, "axes": [{"path": "sensor.preset", "values": ["high"]}]})");
  EXPECT_EQ(hs::plan_trial(bare, 0).config.at("sensor"), resolved_sensor(R"({"preset": "high"})"));
}

TEST(SweepTrialPaths, StoredBaseReadsBackToTheSameTrials) {
  const std::string axes = R"("axes": [{"path": "sensor.preset", "values": ["ideal", "high"]}])";
  // Two bases that resolve alike but name different sensor keys: the ur5e preset's own force
  // noise is 0.1 N, so only the second keeps 0.1 N under the ideal preset.
  const auto implicit = parse_text(R"({"base": {"sensor": {"preset": "ur5e"}}, )" + axes + "}");
  const auto explicit_noise = parse_text(
      R"({"base": {"sensor": {"preset": "ur5e", "force_noise_std_N": 0.1}}, )" + axes + "}");
  EXPECT_EQ(implicit.base, explicit_noise.base);
  EXPECT_NE(implicit.stored_base(), explicit_noise.stored_base());  // so config hashes differ
  EXPECT_EQ(hs::plan_trial(implicit, 0).config.at("sensor").at("force_noise_std_N"), 0.0);
  EXPECT_EQ(hs::plan_trial(explicit_noise, 0).config.at("sensor").at("force_noise_std_N"), 0.1);
  // config.json's base: resolved, the sensor section as the base wrote it.
  const json stored = explicit_noise.stored_base();
  EXPECT_EQ(stored.at("sensor"), json::parse(R"({"preset": "ur5e", "force_noise_std_N": 0.1})"));
  EXPECT_EQ(stored.at("controller"), explicit_noise.base.at("controller"));
  // Read back, it gives the same base, the same stored base and the same trials.
  json read_back = json::parse("{" + axes + "}");
  read_back["base"] = stored;
  const auto again = parse(read_back);
  EXPECT_EQ(again.base, explicit_noise.base);
  EXPECT_EQ(again.stored_base(), stored);
  for (long k = 0; k < again.trial_count(); ++k)
    EXPECT_EQ(hs::plan_trial(again, k).config, hs::plan_trial(explicit_noise, k).config);
  // Without a preset axis the stored base is the resolved base, as before.
  const auto plain = parse_text(R"({"base": {"sensor": {"preset": "high"}},
    "axes": [{"path": "sensor.force_noise_std_N", "values": [0.5]}]})");
  EXPECT_EQ(plain.stored_base(), plain.base);
  EXPECT_EQ(hs::plan_trial(plain, 0).config.at("sensor"),
            resolved_sensor(R"({"preset": "high", "force_noise_std_N": 0.5})"));
}

TEST(SweepTrialPaths, BadPresetValuesAreRefusedBeforeAnyTrial) {
  const std::string unknown = axis_error("{}", "sensor.preset", R"("ideal", "ur5ee")");
  EXPECT_NE(unknown.find(R"(sweep axis sensor.preset = "ur5ee")"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(R"(one of "ideal", "ur5e", "high")"), std::string::npos) << unknown;
  const std::string number = axis_error("{}", "sensor.preset", "3");
  EXPECT_NE(number.find("sweep axis sensor.preset = 3"), std::string::npos) << number;
  const std::string sampled =
      error_of(R"({"base": {}, "axes": [{"path": "sensor.preset", "uniform": [0, 1]}]})");
  EXPECT_NE(sampled.find("sweep.axes[0]: sensor.preset names a preset: sweep it with \"values\""),
            std::string::npos)
      << sampled;
  const std::string whole = error_of(R"({"base": {}, "axes": [
      {"path": "sensor.preset", "values": ["ideal"]},
      {"path": "sensor", "values": [{"preset": "high"}]}]})");
  EXPECT_NE(whole.find("sets sensor whole and sensor.preset has an axis too"), std::string::npos)
      << whole;
}

TEST(SweepTrialPaths, UnsweepablePathsSayWhyAndWhatToSweepInstead) {
  const std::string grip = axis_error("{}", "scene.grip_force_N", "40");
  EXPECT_NE(grip.find("sweep.axes[0]: scene.grip_force_N is the controller's: sweep "
                      "controller.gripper.grip_force_N"),
            std::string::npos)
      << grip;
  const std::string start = axis_error("{}", "scene.start_tcp_position_base_m[2]", "0.3");
  EXPECT_NE(start.find("scene.start_tcp_position_base_m[2] is the controller's: sweep "
                       "controller.task.waypoints.start_m"),
            std::string::npos)
      << start;
  const std::string description = axis_error("{}", "description", R"("a", "b")");
  EXPECT_NE(description.find("description is a label and changes no trial"), std::string::npos)
      << description;
  const std::string version = axis_error(R"({"schema_version": 1})", "schema_version", "2");
  EXPECT_NE(version.find("schema_version is the config format's version"), std::string::npos)
      << version;
  // runner is kept in the resolved form, yet no simulated trial reads it.
  const std::string runner =
      axis_error(R"({"runner": {"frequency_hz": 500}})", "runner.frequency_hz", "250");
  EXPECT_NE(runner.find("runner.frequency_hz is read by ur5e_rtde_runner on the robot, not by a "
                        "simulated trial"),
            std::string::npos)
      << runner;
  // Objects beyond the base's list: the base has to list them.
  const std::string objects = axis_error(R"({"controller": {"placement": {"layers": 2}},
      "trial": {"objects": [{}]}})",
                                         "trial.objects[1].mass_kg", "2");
  EXPECT_NE(objects.find("sweep.axes[0]: unknown path trial.objects[1].mass_kg: trial.objects[1] "
                         "is out of range (trial.objects has 1 element); an axis sets the "
                         "objects the base lists"),
            std::string::npos)
      << objects;
  EXPECT_NE(objects.find("or sweep trial.objects whole"), std::string::npos) << objects;
  // ... which they then are, as is the list whole.
  EXPECT_EQ(axis_error(R"({"controller": {"placement": {"layers": 2}},
      "trial": {"objects": [{}, {}]}})",
                       "trial.objects[1].mass_kg", "2"),
            "");
  EXPECT_EQ(axis_error(R"({"controller": {"placement": {"layers": 2}}})", "trial.objects",
                       R"([], [{"mass_kg": 2}, {}])"),
            "");
  // Latin hypercube dimensions are checked the same way.
  const std::string lhs = error_of(R"({"base": {}, "axes": [{"latin_hypercube": [
      {"path": "scene.grip_force_N", "range": [20, 40]}]}]})");
  EXPECT_NE(lhs.find("sweep.axes[0].latin_hypercube[0]: scene.grip_force_N is the controller's"),
            std::string::npos)
      << lhs;
}

// Every field of the resolved form is an axis: set to its own value, each sweep is accepted.
TEST(SweepTrialPaths, EveryResolvedFieldIsSweepable) {
  const json base = json::parse(R"({"controller": {"placement": {"layers": 2}},
      "trial": {"objects": [{}, {}]}})");
  std::vector<std::pair<std::string, json>> all;
  leaves(hs::resolve_trial_config(base), "", all);
  ASSERT_GT(all.size(), 150u);
  int checked = 0, refused = 0;
  for (const auto& [path, value] : all) {
    // Refused: a label, and the twin's tolerances (they change no trial).
    if (path == "description" || path.rfind("twin.", 0) == 0) {
      ++refused;
      continue;
    }
    json axis = json::object();
    axis["path"] = path;
    axis["values"] = json::array({value});
    json sweep = json::object();
    sweep["base"] = base;
    sweep["axes"] = json::array({axis});
    try {
      const auto spec = parse(sweep);
      EXPECT_EQ(hs::plan_trial(spec, 0).config, spec.base) << path;
      ++checked;
    } catch (const cfg::ConfigError& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
  EXPECT_EQ(checked + refused, static_cast<int>(all.size()));
}

// In the run folder the preset axis's column holds the preset's name; config.json the base's
// sensor section as written.
TEST(SweepTrialPaths, PresetColumnAndStoredConfig) {
  json config = json::parse(R"({
    "base": {"sensor": {"preset": "ur5e", "force_noise_std_N": 0.2}},
    "axes": [{"path": "sensor.preset", "values": ["ideal", "high"]}],
    "trials_per_cell": 2, "master_seed": 3})");
  const auto spec = parse(config);
  config["base"] = spec.stored_base();
  const std::string dir = testing::TempDir() + "sweep_preset_column";
  fs::remove_all(dir);
  hs::SweepOptions options;
  options.out_dir = dir;
  options.threads = 1;
  // The "trial" reports what its sensor would add: the noise of the config it was given.
  const auto trial = [](const hs::TrialPlan& plan, const std::string&) {
    const hs::TrialConfig c = hs::trial_config_from_json(plan.config);
    hs::TrialOutcome o;
    o.metrics = {c.sensor.force_noise_std_N, c.sensor.torque_noise_std_Nm};
    return o;
  };
  hs::run_sweep(config, spec, {"force_noise_std_N", "torque_noise_std_Nm"}, trial, options);
  const auto table = wabench::trace::read_csv(dir + "/trials.csv");
  const std::size_t col = table.column("sensor.preset");
  ASSERT_EQ(table.rows.size(), 4u);
  for (const auto& row : table.rows) {
    const bool ideal = row.at(1) == "0";
    EXPECT_EQ(row.at(col), ideal ? R"("ideal")" : R"("high")");  // the name, as JSON
    EXPECT_EQ(row.at(table.column("force_noise_std_N")), "0.2");
    EXPECT_EQ(row.at(table.column("torque_noise_std_Nm")), ideal ? "0" : "0.2");
  }
  std::ifstream in(dir + "/config.json");
  const json stored = json::parse(in);
  EXPECT_EQ(stored.at("base").at("sensor"),
            json::parse(R"({"preset": "ur5e", "force_noise_std_N": 0.2})"));
  std::ifstream summary_in(dir + "/summary.json");
  const json summary = json::parse(summary_in);
  EXPECT_EQ(summary.at("cells").at(1).at("axes").at("sensor.preset"), "high");
}
