// Sweep runs: thread-count independence, resume after a torn run, shards and merge.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/rigid_plant/rigid_plant.hpp"
#include "harness/sweep/sweep_runner.hpp"
#include "harness/trial/metrics.hpp"
#include "robot/config/controller_config.hpp"
#include "robot/trace/run_files.hpp"

namespace hs = wabench::harness;
namespace cfg = wabench::config;
namespace ctl = wabench::controller;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json resolve(const json& j) {
  json out = json::object();
  out["controller"] =
      cfg::to_json(cfg::controller_params_from_json(j.value("controller", json::object())));
  return out;
}

// A real controller trial against the physics-free rigid plant: enough to exercise the engine.
hs::TrialOutcome rigid_trial(const hs::TrialPlan& plan, const std::string&) {
  ctl::ControllerParams params = cfg::controller_params_from_json(plan.config.at("controller"));
  hs::RigidPlantParams plant = hs::noisy_plant_for(params);
  plant.seed = plan.seed;
  ctl::WrenchAwareController controller(params);
  hs::RigidPlant world(plant);
  hs::TrialMetrics metrics(params, params.task.waypoints.place_m.x());
  ctl::ControllerOutput out;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  long steps = 0;
  while (status == ctl::StepStatus::kOk && steps < 50000) {
    status = controller.step(world.sense(), 0.002, out);
    wabench::trace::TraceTruth truth;
    truth.payload_mass_kg = plant.payload_mass_kg;
    truth.com_from_tcp_base_m = plant.payload_com_from_tcp_base_m;
    truth.payload_com_base_m = world.payload_com_base();
    truth.payload_held = world.payload_attached();
    metrics.add(out, world.tcp_position(), truth);
    world.apply(out, 0.002);
    ++steps;
  }
  hs::TrialOutcome o;
  o.status = status == ctl::StepStatus::kDone ? "ok" : "fault";
  o.metrics = hs::metric_values(metrics.finish());
  o.sim_time_s = static_cast<double>(steps) * 0.002;
  o.physics_steps = steps;
  return o;
}

const char* const kSweep = R"({
  "base": {"controller": {}},
  "axes": [{"paths": ["controller.admittance.stiffness_N_per_m[0]",
                      "controller.admittance.stiffness_N_per_m[1]",
                      "controller.admittance.stiffness_N_per_m[2]"], "values": [300, 1000]},
           {"path": "controller.placement.correction", "values": [true, false]},
           {"path": "controller.com.window_s", "uniform": [1.0, 2.0]}],
  "trials_per_cell": 3, "master_seed": 7})";

struct Sweep {
  json config = json::parse(kSweep);
  hs::SweepSpec spec = hs::parse_sweep(config, ".", resolve);
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = testing::TempDir() + "sweep_" + name;
  fs::remove_all(dir);
  return dir;
}

hs::SweepReport run(const Sweep& s, const std::string& dir, int threads, bool resume = false,
                    int shard = 1, int shards = 1) {
  hs::SweepOptions o;
  o.out_dir = dir;
  o.threads = threads;
  o.resume = resume;
  o.shard_index = shard;
  o.shard_count = shards;
  return hs::run_sweep(s.config, s.spec, hs::metric_names(), rigid_trial, o);
}

}  // namespace

TEST(SweepRunner, ResultsDoNotDependOnTheThreadCount) {
  const Sweep s;
  const auto one = fresh_dir("one");
  const auto two = fresh_dir("two");
  const auto r1 = run(s, one, 1);
  const auto r2 = run(s, two, 2);
  EXPECT_EQ(r1.ran, 12);
  EXPECT_EQ(r2.threads, 2);
  EXPECT_EQ(slurp(one + "/trials.csv"), slurp(two + "/trials.csv"));
  EXPECT_EQ(slurp(one + "/summary.json"), slurp(two + "/summary.json"));
  const auto summary = json::parse(slurp(one + "/summary.json"));
  ASSERT_EQ(summary["cells"].size(), 4u);
  EXPECT_EQ(summary["cells"][0]["count"], 3);
  EXPECT_EQ(summary["cells"][0]["axes"]["controller.placement.correction"], true);
  EXPECT_FALSE(summary["cells"][0]["axes"].contains("controller.com.window_s"));  // sampled
  EXPECT_EQ(summary["cells"][0]["ok_rate"], 1.0);
  const auto manifest = json::parse(slurp(one + "/manifest.json"));
  EXPECT_TRUE(manifest["completed"].get<bool>());
  EXPECT_EQ(manifest["trial_count"], 12);
}

TEST(SweepRunner, ResumesATornRunToTheSameRows) {
  const Sweep s;
  const auto full = fresh_dir("full");
  run(s, full, 2);
  // A kill mid-run: rows in completion order, some missing, the last one torn.
  const auto torn = fresh_dir("torn");
  run(s, torn, 1);
  {
    std::string text = slurp(torn + "/trials.csv");
    std::vector<std::string> lines;
    std::stringstream ss(text);
    for (std::string l; std::getline(ss, l);) lines.push_back(l);
    std::ofstream out(torn + "/trials.csv", std::ios::trunc);
    out << lines[0] << '\n' << lines[5] << '\n' << lines[2] << '\n' << lines[7].substr(0, 20);
    json m = json::parse(slurp(torn + "/manifest.json"));
    m["completed"] = false;
    std::ofstream(torn + "/manifest.json") << m.dump(2);
  }
  const auto r = run(s, torn, 2, /*resume=*/true);
  EXPECT_EQ(r.resumed, 2);
  EXPECT_EQ(r.ran, 10);
  EXPECT_EQ(slurp(torn + "/trials.csv"), slurp(full + "/trials.csv"));
  EXPECT_EQ(slurp(torn + "/summary.json"), slurp(full + "/summary.json"));
}

TEST(SweepRunner, RefusesAFolderOfAnotherConfigOrWithoutResume) {
  const Sweep s;
  const auto dir = fresh_dir("refuse");
  run(s, dir, 2);
  EXPECT_THROW(run(s, dir, 2), cfg::ConfigError);  // exists, no --resume
  Sweep other;
  other.config["master_seed"] = 8;
  other.spec = hs::parse_sweep(other.config, ".", resolve);
  try {
    run(other, dir, 2, true);
    FAIL();
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("another config"), std::string::npos);
  }
}

// Rewrites a finished run's trials.csv as `lines` (header first) and marks it incomplete.
void tamper(const std::string& dir, const std::vector<std::string>& lines) {
  std::ofstream out(dir + "/trials.csv", std::ios::trunc);
  for (const auto& l : lines) out << l << '\n';
  json m = json::parse(slurp(dir + "/manifest.json"));
  m["completed"] = false;
  std::ofstream(dir + "/manifest.json") << m.dump(2);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> lines;
  std::stringstream ss(slurp(path));
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  return lines;
}

TEST(SweepRunner, ResumeKeepsAnIdenticalDuplicateOnceAndRefusesAConflictingOne) {
  const Sweep s;
  const auto full = fresh_dir("dup_full");
  run(s, full, 2);
  const auto dup = fresh_dir("dup");
  run(s, dup, 2);
  auto lines = lines_of(dup + "/trials.csv");
  tamper(dup, {lines[0], lines[1], lines[2], lines[2], lines[3]});
  const auto r = run(s, dup, 2, /*resume=*/true);
  EXPECT_EQ(r.resumed, 3);
  EXPECT_EQ(slurp(dup + "/trials.csv"), slurp(full + "/trials.csv"));
  EXPECT_EQ(slurp(dup + "/summary.json"), slurp(full + "/summary.json"));
  EXPECT_EQ(json::parse(slurp(dup + "/summary.json"))["cells"][0]["count"], 3);

  std::string conflicting = lines[2];
  conflicting.back() = conflicting.back() == '1' ? '2' : '1';
  tamper(dup, {lines[0], lines[1], lines[2], conflicting});
  try {
    run(s, dup, 2, true);
    ADD_FAILURE() << "resumed with two different rows for one trial";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("two different rows for trial 1"), std::string::npos)
        << e.what();
  }
  tamper(dup, {lines[0], "x7" + lines[1].substr(1)});
  try {
    run(s, dup, 2, true);
    ADD_FAILURE() << "resumed with a garbage trial index";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("trials.csv row 1: trial index 'x7"), std::string::npos)
        << e.what();
  }
}

TEST(SweepRunner, OneWriterPerRunFolder) {
  const Sweep s;
  const auto dir = fresh_dir("locked");
  run(s, dir, 2);
  {
    // Another writer holds the folder (a second open file description locks apart).
    const wabench::trace::RunFolderLock holder(dir);
    try {
      run(s, dir, 2, true);
      ADD_FAILURE() << "resumed a folder another writer holds";
    } catch (const wabench::trace::RunFolderBusy& e) {
      EXPECT_NE(std::string(e.what()).find("(pid " + std::to_string(::getpid()) + ")"),
                std::string::npos)
          << e.what();
    }
  }
  // A holder that dies leaves no stale lock.
  const pid_t child = fork();
  if (child == 0) {
    const wabench::trace::RunFolderLock held(dir);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_NO_THROW(run(s, dir, 2, true));
  // --out naming a file is refused, and the file stays.
  const std::string file = fresh_dir("a_file");
  std::ofstream(file) << "keep me\n";
  EXPECT_THROW(run(s, file, 2), cfg::ConfigError);
  EXPECT_EQ(slurp(file), "keep me\n");
}

TEST(SweepRunner, ShardsMergeIntoTheUnshardedRun) {
  const Sweep s;
  const auto full = fresh_dir("unsharded");
  run(s, full, 2);
  const auto a = fresh_dir("shard1");
  const auto b = fresh_dir("shard2");
  const auto c = fresh_dir("shard3");
  EXPECT_EQ(run(s, a, 1, false, 1, 3).shard_trials, 4);
  run(s, b, 1, false, 2, 3);
  run(s, c, 1, false, 3, 3);
  const auto merged = fresh_dir("merged");
  hs::merge_sweeps({a, b, c}, merged);
  EXPECT_EQ(slurp(merged + "/trials.csv"), slurp(full + "/trials.csv"));
  EXPECT_EQ(slurp(merged + "/summary.json"), slurp(full + "/summary.json"));
  EXPECT_THROW(hs::merge_sweeps({a, b}, fresh_dir("partial")), cfg::ConfigError);
  EXPECT_THROW(hs::merge_sweeps({a, a, b, c}, fresh_dir("merged_twice")), cfg::ConfigError);
}
