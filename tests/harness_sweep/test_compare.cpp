// Comparing run folders: cells matched by axis values, Welch figures, regression rules, errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "harness/sweep/compare.hpp"
#include "robot/config/json_fields.hpp"

namespace hs = wabench::harness;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A run folder with one grid axis (named by `axes`) and metrics err_m and balanced: rows
// (axis value, err, balanced).
std::string make_run(const std::string& name, const json& axes,
                     const std::vector<std::tuple<int, double, int>>& rows) {
  const fs::path dir = fs::temp_directory_path() / ("wabench_compare_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "config.json") << json{{"base", json::object()}, {"axes", axes}}.dump();
  std::ofstream csv(dir / "trials.csv");
  csv << "index,cell,replicate,seed," << axes.at(0).at("path").get<std::string>()
      << ",status,err_m,balanced\n";
  long index = 0;
  for (const auto& [k, err, balanced] : rows) {
    csv << index << ',' << k << ",0," << index + 1 << ',' << k << ",ok," << err << ',' << balanced
        << '\n';
    ++index;
  }
  return dir.string();
}

const json kAxisK = json::array({{{"path", "k"}, {"values", {1, 2}}}});

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const wabench::config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Compare, MatchesCellsByAxisValuesAndGivesWelchFigures) {
  // B lists its cells in the other order; k=1 differs by +1 mm, k=2 not at all.
  const auto a = make_run(
      "a", kAxisK, {{1, 0.001, 1}, {1, 0.0012, 1}, {1, 0.0011, 1}, {2, 0.005, 0}, {2, 0.006, 0}});
  const auto b = make_run(
      "b", kAxisK, {{2, 0.005, 0}, {2, 0.006, 0}, {1, 0.002, 1}, {1, 0.0022, 1}, {1, 0.0021, 1}});
  const auto c = hs::compare_runs(a, b);
  ASSERT_EQ(c.cells.size(), 2u);
  EXPECT_EQ(c.cells[0].axes, json({{"k", 1}}));
  const auto& err1 = c.cells[0].metrics.at(0);
  EXPECT_EQ(err1.metric, "err_m");
  EXPECT_EQ(err1.a.count, 3);
  EXPECT_NEAR(err1.welch.difference, 0.001, 1e-12);
  EXPECT_LT(err1.welch.ci95_low, 0.001);
  EXPECT_GT(err1.welch.ci95_high, 0.001);
  EXPECT_LT(err1.welch.p_value, 1e-3);
  const auto& err2 = c.cells[1].metrics.at(0);
  EXPECT_NEAR(err2.welch.difference, 0.0, 1e-15);
  EXPECT_NEAR(err2.welch.p_value, 1.0, 1e-12);
  EXPECT_TRUE(c.only_in_a.empty());
  EXPECT_TRUE(c.only_in_b.empty());

  // Larger error is worse: the k=1 cell regresses beyond 0.5 mm, not beyond 2 mm.
  auto r = hs::find_regressions(c, {hs::parse_fail_rule("err_m:0.0005")}, 0.05);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].axes, json({{"k", 1}}));
  EXPECT_TRUE(hs::find_regressions(c, {hs::parse_fail_rule("err_m:0.002")}, 0.05).empty());
  // A significance level nothing reaches lets no difference through.
  EXPECT_TRUE(hs::find_regressions(c, {hs::parse_fail_rule("err_m:0.0005")}, 1e-12).empty());
  // Smaller is worse for a negative limit: B improved nothing on balanced.
  EXPECT_TRUE(hs::find_regressions(c, {hs::parse_fail_rule("balanced:-0.1")}, 0.05).empty());
  const auto reversed = hs::compare_runs(b, a);
  EXPECT_EQ(hs::find_regressions(reversed, {hs::parse_fail_rule("err_m:-0.0005")}, 0.05).size(),
            1u);

  const json j = hs::to_json(c, r);
  EXPECT_TRUE(j.at("regressed").get<bool>());
  EXPECT_NEAR(j.at("cells").at(0).at("metrics").at("err_m").at("difference").get<double>(), 0.001,
              1e-12);
}

TEST(Compare, MismatchedOrMissingInputIsAClearError) {
  const auto a = make_run("a2", kAxisK, {{1, 0.001, 1}, {2, 0.002, 1}});
  const json other_axis = json::array({{{"path", "q"}, {"values", {1, 2}}}});
  const auto b = make_run("b2", other_axis, {{1, 0.001, 1}});
  EXPECT_NE(error_of([&] { hs::compare_runs(a, b); }).find("mismatched sweeps"), std::string::npos);
  const auto c = make_run("c2", kAxisK, {{7, 0.001, 1}});
  EXPECT_NE(error_of([&] { hs::compare_runs(a, c); }).find("no cell"), std::string::npos);
  EXPECT_NE(error_of([&] { hs::compare_runs(a, "/nonexistent"); }).find("not a run folder"),
            std::string::npos);
  EXPECT_NE(error_of([&] { hs::compare_runs(a, a, {"nope_m"}); }).find("nope_m"),
            std::string::npos);
  EXPECT_NE(error_of([] { hs::parse_fail_rule("err_m"); }).find("METRIC:DELTA"), std::string::npos);
  EXPECT_NE(error_of([] { hs::parse_fail_rule("err_m:1mm"); }).find("METRIC:DELTA"),
            std::string::npos);
  const auto same = hs::compare_runs(a, a);
  EXPECT_NE(error_of([&] {
              hs::find_regressions(same, {{"nope_m", 0.1}}, 0.05);
            }).find("nope_m"),
            std::string::npos);
  // A run that is not complete, or one shard of a sweep, is refused.
  const auto partial = make_run("partial", kAxisK, {{1, 0.001, 1}});
  std::ofstream(fs::path(partial) / "manifest.json") << R"({"completed": false, "shard": "1/1"})";
  EXPECT_NE(error_of([&] { hs::compare_runs(a, partial); }).find("is not complete"),
            std::string::npos);
  std::ofstream(fs::path(partial) / "manifest.json") << R"({"completed": true, "shard": "2/4"})";
  EXPECT_NE(error_of([&] { hs::compare_runs(partial, a); }).find("is shard 2/4"),
            std::string::npos);
}
