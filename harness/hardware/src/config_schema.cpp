#include "harness/hardware/config_schema.hpp"

#include "harness/sensor/sensor_model.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/config/json_schema.hpp"
#include "robot/runner/runner_params.hpp"

namespace wabench::harness {

nlohmann::json trial_config_schema() {
  using config::schema_of;
  nlohmann::json sensor = schema_of(SensorParams{});
  // The preset is where the sensor's fields start, not a field (sensor_params_from_json).
  nlohmann::json presets = nlohmann::json::array();
  for (const auto& name : sensor_preset_names()) presets.push_back(name);
  sensor["properties"]["preset"] = {{"type", "string"}, {"enum", presets}};
  const nlohmann::json properties = {
      {"description", {{"type", "string"}}},
      {"schema_version", {{"description", "the config format's version; not read"}}},
      {"scene", schema_of(WorldParams::defaults())},
      {"controller", schema_of(controller::ControllerParams{})},
      {"sensor", sensor},
      {"trial", schema_of(TrialParams{})},
      {"runner", schema_of(runner::RunnerParams{})},
      {"twin", schema_of(TwinParams{})},
  };
  return {{"$schema", "http://json-schema.org/draft-07/schema#"},
          {"title", "wabench trial config"},
          {"description",
           "One trial: the scene, the controller, the sensor model, the trial, the UR5e runner "
           "and the twin's tolerances. Checks that relate two fields are the programs' own."},
          {"type", "object"},
          {"properties", properties},
          {"additionalProperties", false}};
}

}  // namespace wabench::harness
