// JSON form of the controller parameters: round trip, defaults congruence, strict errors.
#include <gtest/gtest.h>

#include <fstream>

#include "robot/config/controller_config.hpp"

namespace cfg = wabench::config;
namespace ctl = wabench::controller;
using nlohmann::json;

namespace {

std::string error_of(const json& j) {
  try {
    cfg::controller_params_from_json(j);
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ControllerConfig, RoundTripKeepsEveryField) {
  ctl::ControllerParams p;
  p.admittance.stiffness_N_per_m = ctl::Vec3(100.0, 2000.0, 5000.0);
  p.admittance.damping_N_s_per_m = ctl::Vec3(50.0, 60.0, 70.0);
  p.tool.raw_wrench_frame = ctl::WrenchFrame::kBase;
  p.conditioning.acceleration_source = ctl::AccelerationSource::kTcpSpeedDerivative;
  p.mass.method = ctl::MassMethod::kZAxis;
  p.com.placement_source = ctl::ComEstimateSource::kFiltered;
  p.placement.layers = 3;
  p.placement.correction = false;
  p.task.waypoints.place_m = ctl::Vec3(-0.3, 0.3, 0.0123456789012345);
  p.com.max_std_m = 0.1 + 0.2;  // not exactly representable in decimal: must survive exactly
  const json j = cfg::to_json(p);
  const ctl::ControllerParams back = cfg::controller_params_from_json(j);
  EXPECT_EQ(cfg::to_json(back), j);
  EXPECT_EQ(back.com.max_std_m, p.com.max_std_m);
  EXPECT_EQ(back.task.waypoints.place_m, p.task.waypoints.place_m);
  ASSERT_TRUE(back.admittance.damping_N_s_per_m.has_value());
  EXPECT_EQ(*back.admittance.damping_N_s_per_m, *p.admittance.damping_N_s_per_m);
  EXPECT_EQ(back.mass.method, ctl::MassMethod::kZAxis);
  // Through text as well.
  EXPECT_EQ(cfg::to_json(cfg::controller_params_from_json(json::parse(j.dump()))), j);
}

TEST(ControllerConfig, ShippedDefaultsEqualTheStructDefaults) {
  const json file = cfg::read_json_file(WABENCH_SWEEPS_DIR "/controller_defaults.json");
  EXPECT_EQ(file, cfg::to_json(ctl::ControllerParams{}))
      << "regenerate with: build/bin/controller_demo --dump-config > "
         "sweeps/controller_defaults.json";
  EXPECT_EQ(cfg::to_json(cfg::controller_params_from_json(file)),
            cfg::to_json(ctl::ControllerParams{}));
}

TEST(ControllerConfig, MissingKeysKeepDefaults) {
  const auto p = cfg::controller_params_from_json(json::parse(R"({"admittance": {}})"));
  EXPECT_EQ(cfg::to_json(p), cfg::to_json(ctl::ControllerParams{}));
}

TEST(ControllerConfig, UnknownKeyIsNamedWithItsPath) {
  const auto msg = error_of(json::parse(R"({"admittance": {"stifness_N_per_m": [1, 2, 3]}})"));
  EXPECT_NE(msg.find("unknown key controller.admittance.stifness_N_per_m"), std::string::npos)
      << msg;
  EXPECT_NE(error_of(json::parse(R"({"admitance": {}})")).find("controller.admitance"),
            std::string::npos);
}

TEST(ControllerConfig, WrongTypesAndSizesAreNamed) {
  EXPECT_NE(error_of(json::parse(R"({"admittance": {"mass_kg": "4"}})"))
                .find("controller.admittance.mass_kg: got \"4\", expected an array of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"admittance": {"mass_kg": [4, 4]}})"))
                .find("controller.admittance.mass_kg"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"admittance": {"mass_kg": [4, true, 4]}})"))
                .find("controller.admittance.mass_kg[1]"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"placement": {"layers": 2.5}})"))
                .find("controller.placement.layers: got 2.5, expected an integer"),
            std::string::npos);
  const auto enum_msg = error_of(json::parse(R"({"mass": {"method": "median"}})"));
  EXPECT_NE(enum_msg.find("controller.mass.method"), std::string::npos) << enum_msg;
  EXPECT_NE(enum_msg.find("\"least_squares\""), std::string::npos) << enum_msg;
}

TEST(ControllerConfig, OutOfRangeValuesAreRejectedAfterParsing) {
  const auto msg =
      error_of(json::parse(R"({"admittance": {"stiffness_N_per_m": [300, -1, 300]}})"));
  EXPECT_NE(msg.find("admittance.stiffness_N_per_m[1]"), std::string::npos) << msg;
  const auto neg = error_of(json::parse(R"({"tool": {"mass_kg": -0.5}})"));
  EXPECT_NE(neg.find("tool.mass_kg"), std::string::npos) << neg;
}

TEST(ControllerConfig, FileErrorsNameTheFile) {
  try {
    cfg::read_json_file("/nonexistent/controller.json");
    FAIL();
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/controller.json"), std::string::npos);
  }
  const std::string path = testing::TempDir() + "broken.json";
  std::ofstream(path) << "{\"admittance\": {";
  try {
    cfg::read_json_file(path);
    FAIL();
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
}

TEST(TrialConfigSections, OneListForWabenchAndTheRunner) {
  EXPECT_NO_THROW(cfg::check_trial_config_sections(
      json::parse(R"({"description": "", "schema_version": 1, "scene": {}, "controller": {},
                      "sensor": {}, "trial": {}, "runner": {}})"),
      "a.json"));
  try {
    cfg::check_trial_config_sections(json::parse(R"({"controler": {}})"), "a.json");
    ADD_FAILURE() << "a misspelt section was accepted";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key controler in a.json (known: description"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(cfg::check_trial_config_sections(json::parse("[1]"), "a.json"), cfg::ConfigError);
}
