// Run-folder files: hashes, atomic JSON writes, build identity.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "robot/trace/run_files.hpp"

namespace hs = wabench::trace;

TEST(RunFiles, Sha256OfKnownVectors) {
  EXPECT_EQ(hs::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hs::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(RunFiles, ConfigHashIgnoresKeyOrderButNotValues) {
  const auto a = nlohmann::json::parse(R"({"x": 1, "y": {"b": 2, "a": [1, 2]}})");
  const auto b = nlohmann::json::parse(R"({"y": {"a": [1, 2], "b": 2}, "x": 1})");
  const auto c = nlohmann::json::parse(R"({"y": {"a": [1, 2], "b": 3}, "x": 1})");
  EXPECT_EQ(hs::config_hash(a), hs::config_hash(b));
  EXPECT_NE(hs::config_hash(a), hs::config_hash(c));
}

TEST(RunFiles, AtomicJsonWriteLeavesNoTemporary) {
  const std::string path = testing::TempDir() + "run_files_test.json";
  hs::write_json_atomic(path, nlohmann::json{{"schema_version", hs::kResultSchemaVersion}});
  std::ifstream in(path);
  EXPECT_EQ(nlohmann::json::parse(in).at("schema_version"), hs::kResultSchemaVersion);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(hs::write_json_atomic("/nonexistent-dir/x.json", {}), std::runtime_error);
}

TEST(RunFiles, BuildInfoIsFilled) {
  EXPECT_FALSE(hs::build_info().version.empty());
  EXPECT_FALSE(hs::build_info().compiler.empty());
}
