// Sweep specs: path addressing, planning reproducible from (spec, index), up-front errors.
#include <gtest/gtest.h>

#include <set>

#include "harness/sweep/json_path.hpp"
#include "harness/sweep/sweep_spec.hpp"
#include "robot/config/controller_config.hpp"

namespace hs = wabench::harness;
namespace cfg = wabench::config;
using nlohmann::json;

namespace {

// A trial config holding just the controller, resolved through its strict parser.
json resolve(const json& j) {
  json out = json::object();
  out["controller"] =
      cfg::to_json(cfg::controller_params_from_json(j.value("controller", json::object())));
  return out;
}

hs::SweepSpec parse(const std::string& text) {
  return hs::parse_sweep(json::parse(text), ".", resolve);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(JsonPath, GetAndSet) {
  json j = json::parse(R"({"a": {"b": [1.5, 2.5], "c": true}})");
  EXPECT_EQ(hs::json_at(j, "a.b[1]"), 2.5);
  hs::json_set(j, "a.b[0]", 7);
  EXPECT_EQ(j["a"]["b"][0], 7);
  EXPECT_THROW(hs::json_set(j, "a.c", 1.0), cfg::ConfigError);  // bool field, number value
  EXPECT_THROW(hs::json_at(j, "a.d"), cfg::ConfigError);
  EXPECT_THROW(hs::json_at(j, "a.b[2]"), cfg::ConfigError);
  EXPECT_THROW(hs::parse_json_path("a..b"), cfg::ConfigError);
  EXPECT_THROW(hs::parse_json_path("a[x]"), cfg::ConfigError);
}

TEST(SweepSpec, GridCellsAndReproduciblePlans) {
  const auto spec = parse(R"({
    "base": {"controller": {"placement": {"layers": 1}}},
    "axes": [
      {"paths": ["controller.admittance.stiffness_N_per_m[0]",
                 "controller.admittance.stiffness_N_per_m[1]",
                 "controller.admittance.stiffness_N_per_m[2]"], "values": [100, 300, 1000]},
      {"path": "controller.placement.correction", "values": [true, false]},
      {"path": "controller.admittance.mass_kg[2]", "uniform": [2.0, 6.0]}],
    "trials_per_cell": 4, "master_seed": 42})");
  EXPECT_EQ(spec.cell_count(), 6);
  EXPECT_EQ(spec.trial_count(), 24);
  std::set<std::uint64_t> seeds;
  for (long k = 0; k < spec.trial_count(); ++k) {
    const auto p = hs::plan_trial(spec, k);
    EXPECT_EQ(p.cell, k / 4);
    seeds.insert(p.seed);
    // Linked paths carry one value; the last grid axis varies fastest.
    const auto& K = p.config["controller"]["admittance"]["stiffness_N_per_m"];
    EXPECT_EQ(K[0], K[2]);
    EXPECT_EQ(p.axis_values[1].get<bool>(), (p.cell % 2) == 0);
    const double m = p.axis_values[2].get<double>();
    EXPECT_GE(m, 2.0);
    EXPECT_LE(m, 6.0);
    // Same (spec, index): the same plan, whatever else ran before.
    EXPECT_EQ(hs::plan_trial(spec, k).config, p.config);
  }
  EXPECT_EQ(seeds.size(), 24u);
  EXPECT_EQ(hs::plan_trial(spec, 0).axis_values[0], 100);
  EXPECT_EQ(hs::plan_trial(spec, 23).axis_values[0], 1000);
}

TEST(SweepSpec, LatinHypercubeStratifiesEachCell) {
  const auto spec = parse(R"({
    "base": {},
    "axes": [{"path": "controller.placement.correction", "values": [true, false]},
             {"latin_hypercube": [{"path": "controller.admittance.mass_kg[0]", "range": [1.0, 9.0]},
                                  {"path": "controller.admittance.mass_kg[1]", "range": [1.0, 9.0]}]}],
    "trials_per_cell": 8, "master_seed": 3})");
  for (long cell = 0; cell < 2; ++cell) {
    for (int dim = 1; dim <= 2; ++dim) {
      std::set<int> strata;
      for (int r = 0; r < 8; ++r) {
        const double v =
            hs::plan_trial(spec, cell * 8 + r).axis_values[static_cast<std::size_t>(dim)];
        strata.insert(static_cast<int>((v - 1.0) / 1.0));
      }
      EXPECT_EQ(strata.size(), 8u) << "cell " << cell << " dimension " << dim;
    }
  }
}

TEST(SweepSpec, ErrorsNameThePathBeforeAnyTrial) {
  EXPECT_NE(
      error_of(
          R"({"base": {}, "axes": [{"path": "controller.admittance.stifness_N_per_m[0]", "values": [1]}]})")
          .find("unknown path controller.admittance.stifness_N_per_m[0]"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          R"({"base": {}, "axes": [{"path": "controller.placement.correction", "values": [3]}]})")
          .find("wrong type for controller.placement.correction"),
      std::string::npos);
  const auto range = error_of(
      R"({"base": {}, "axes": [{"path": "controller.admittance.stiffness_N_per_m[0]", "values": [300, -5]}]})");
  EXPECT_NE(range.find("sweep axis controller.admittance.stiffness_N_per_m[0] = -5"),
            std::string::npos)
      << range;
  EXPECT_NE(range.find("admittance.stiffness_N_per_m[0]"), std::string::npos);
  EXPECT_NE(
      error_of(
          R"({"base": {}, "axes": [{"path": "controller.admittance.mass_kg[0]", "uniform": [-1, 2]}]})")
          .find("= -1"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"base": {}, "axs": []})").find("unknown key sweep.axs"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"axes": []})").find("exactly one of"), std::string::npos);
  EXPECT_NE(error_of(R"({"base": {}, "trials_per_cell": 0})").find("trials_per_cell"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"base": {"controller": {"admittance": {"mass_kg": [1, 2]}}}})")
                .find("controller.admittance.mass_kg"),
            std::string::npos);
}

TEST(SweepSpec, AGridOverTrialSeedNamesTheSeeds) {
  // The resolved base carries trial.seed, as a trial config does.
  const auto with_seed = [](const json& j) {
    json out = resolve(j);
    out["trial"] = {{"seed", j.at("trial").at("seed")}};
    return out;
  };
  const auto spec = hs::parse_sweep(json::parse(R"({
      "base": {"trial": {"seed": 1}},
      "axes": [{"path": "trial.seed", "values": [3, 1, 10]}],
      "trials_per_cell": 1, "master_seed": 5})"),
                                    ".", with_seed);
  ASSERT_EQ(spec.trial_count(), 3);
  const std::uint64_t expected[] = {3, 1, 10};
  for (long k = 0; k < 3; ++k) {
    const auto plan = hs::plan_trial(spec, k);
    EXPECT_EQ(plan.seed, expected[k]);
    EXPECT_EQ(plan.config.at("trial").at("seed").get<std::uint64_t>(), expected[k]);
  }
  // Without the axis the seed is derived from (master_seed, index), not the base's.
  const auto derived = hs::parse_sweep(
      json::parse(R"({"base": {"trial": {"seed": 1}}, "trials_per_cell": 2, "master_seed": 5})"),
      ".", with_seed);
  EXPECT_NE(hs::plan_trial(derived, 0).seed, hs::plan_trial(derived, 1).seed);
}

// "set" writes keys into the base before it is resolved: two keys that are only valid together
// (no excitation needs the transport creep check) change at once, which two axes checked one at a
// time against the base cannot do.
TEST(SweepSpec, SetWritesKeysThatBelongTogetherIntoTheBase) {
  const std::string axis =
      R"("axes": [{"path": "controller.slip.handling", "values": ["none", "level"]}])";
  const auto alone = error_of(
      R"({"base": {}, "axes": [{"path": "controller.com.excitation_accel_m_per_s2", "values": [0]}]})");
  EXPECT_NE(alone.find("controller.com.excitation_accel_m_per_s2"), std::string::npos) << alone;
  const auto spec = parse(R"({"base": {"controller": {"com": {"window_s": 2.0}}}, "set": {
      "controller.com.excitation_accel_m_per_s2": 0.0, "controller.slip.creep_check": "transport"},
      )" + axis + "}");
  EXPECT_EQ(spec.base.at("controller").at("slip").at("creep_check"), "transport");
  EXPECT_EQ(spec.base.at("controller").at("com").at("excitation_accel_m_per_s2"), 0.0);
  EXPECT_EQ(spec.base.at("controller").at("com").at("window_s"), 2.0);  // the rest kept
  EXPECT_NE(error_of(R"({"base": {}, "set": {"controller.slip.creep_chek": "excited"}})")
                .find("creep_chek"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"base": {}, "set": {"controller.com[0]": 1}})")
                .find("sweep.set.controller.com[0]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"base": {"controller": 3}, "set": {"controller.com.window_s": 1}})")
                .find("sweep.set.controller.com.window_s"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"base": {}, "set": [1]})").find("sweep.set"), std::string::npos);
}
