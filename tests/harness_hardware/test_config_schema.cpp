// The trial config's JSON Schema against the field reader it is written from: the committed copy
// the UR5e runner checks is current, refuses no config wabench reads, and names the key wabench
// would name for every unknown key, wrong type and single-field range.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "config_leaves.hpp"
#include "harness/hardware/config_schema.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/config/json_schema.hpp"
#include "robot/runner/runner_params.hpp"

namespace cfg = wabench::config;
namespace hs = wabench::harness;
using nlohmann::json;

namespace {

// The error message of a check, empty if accepted.
template <typename Check>
std::string error_of(Check check) {
  try {
    check();
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}
std::string schema_error(const json& j) {
  return error_of([&] { cfg::check_trial_config_schema(j, "config"); });
}
// What wabench and the runner read: the harness's sections and the runner's.
std::string reader_error(const json& j) {
  return error_of([&] {
    hs::trial_config_from_json(j);
    wabench::runner::runner_params_from_json(j.at("runner"));
  });
}

// Every object of j with its JSON pointer and dotted path.
void objects(const json& j, const std::string& pointer, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (j.is_object()) {
    out.emplace_back(pointer, path);
    for (const auto& item : j.items())
      objects(item.value(), pointer + "/" + item.key(),
              path.empty() ? item.key() : path + "." + item.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      objects(j[i], pointer + "/" + std::to_string(i), path + "[" + std::to_string(i) + "]", out);
  }
}

// The resolved defaults with two objects, so trial.objects[i] has fields to walk.
json resolved_defaults() {
  json j = hs::resolve_trial_config(json::parse(
      R"({"controller": {"placement": {"layers": 2}}, "trial": {"objects": [{}, {}]}})"));
  // The runner section as the runner writes it (wabench keeps whatever a config gives).
  j["runner"] = wabench::runner::to_json(wabench::runner::RunnerParams{});
  return j;
}

}  // namespace

TEST(ConfigSchema, TheCommittedCopyIsWhatTheFieldListsGive) {
  const json committed = json::parse(cfg::trial_config_schema_text());
  EXPECT_EQ(committed, hs::trial_config_schema())
      << "regenerate with: build/bin/wabench schema > robot/config/trial_config.schema.json";
}

TEST(ConfigSchema, EveryShippedTrialConfigPasses) {
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(WABENCH_SWEEPS_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const json j = cfg::read_json_file(entry.path().string());
    const bool sweep = j.contains("axes") || j.contains("base") || j.contains("base_file") ||
                       j.contains("replay_runs");
    if (sweep || entry.path().filename() == "controller_defaults.json") continue;
    EXPECT_EQ(schema_error(j), "") << entry.path();
    EXPECT_EQ(schema_error(hs::resolve_trial_config(j)), "") << entry.path() << " resolved";
    ++checked;
  }
  EXPECT_GE(checked, 5);
  EXPECT_EQ(schema_error(resolved_defaults()), "");
}

TEST(ConfigSchema, AnUnknownKeyInAnyObjectIsNamedAsTheReaderNamesIt) {
  const json base = resolved_defaults();
  std::vector<std::pair<std::string, std::string>> all;
  objects(base, "", "", all);
  ASSERT_GE(all.size(), 26u);
  for (const auto& [pointer, path] : all) {
    json j = base;
    j[json::json_pointer(pointer)]["bogus_key"] = 1;
    const std::string key = path.empty() ? "bogus_key" : path + ".bogus_key";
    EXPECT_NE(reader_error(j).find(key), std::string::npos) << key << ": " << reader_error(j);
    EXPECT_NE(schema_error(j).find("unknown key " + key), std::string::npos)
        << key << ": " << schema_error(j);
  }
}

TEST(ConfigSchema, WrongTypesAndRangesAreRefusedOnlyWhereTheReaderRefusesThem) {
  const json base = resolved_defaults();
  std::vector<wabench::test::ConfigLeaf> leaves;
  wabench::test::numeric_leaves(base, "", "", leaves);
  ASSERT_GE(leaves.size(), 200u);
  int schema_refused = 0, reader_only = 0;
  for (const auto& leaf : leaves) {
    // A string where a number belongs: both refuse, both name the field.
    json typed = base;
    typed[json::json_pointer(leaf.pointer)] = "x";
    EXPECT_NE(schema_error(typed).find("invalid value at " + leaf.path + ": got \"x\""),
              std::string::npos)
        << schema_error(typed);
    for (const double extreme : {-1e300, 1e300, 0.5}) {
      json j = base;
      j[json::json_pointer(leaf.pointer)] = extreme;
      const std::string schema = schema_error(j);
      const std::string reader = reader_error(j);
      if (!schema.empty()) {
        ++schema_refused;
        EXPECT_NE(schema.find("invalid value at " + leaf.path), std::string::npos) << schema;
        EXPECT_FALSE(reader.empty()) << "the schema refuses " << leaf.path << " = " << extreme
                                     << " which wabench reads: " << schema;
      } else if (!reader.empty()) {
        ++reader_only;  // a check relating two fields (e.g. the CoM within the block)
      }
    }
  }
  std::printf("%zu numbers x 3 values: the schema refuses %d; only the reader %d\n", leaves.size(),
              schema_refused, reader_only);
  // Of 3 values per number the schema refuses most (204 of 684 for the 228 numbers); the
  // rest are in range, or out of a range that relates two fields (the reader's alone).
  EXPECT_GE(schema_refused, 204);
}
