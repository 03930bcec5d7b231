#pragma once
/// The JSON Schema of a trial config, from the field lists of every section. The UR5e runner,
/// which links no harness code, checks the simulator's sections (scene, sensor, trial, twin)
/// against the committed copy, robot/config/trial_config.schema.json; a test keeps that copy
/// equal to this.

#include <nlohmann/json.hpp>

namespace wabench::harness {

/// Draft 7: every key each section accepts, with its type, its rule as minimum / maximum, enum
/// names and vector sizes; no defaults (the resolved config.json of a run lists them).
nlohmann::json trial_config_schema();

}  // namespace wabench::harness
