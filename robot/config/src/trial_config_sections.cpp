// The top-level sections of a trial config, the one file that wabench and the UR5e runner both
// read. wabench reads every section; the runner reads the robot layer's own (controller, runner)
// and skips the simulator's (scene, sensor, trial, twin), which the harness reads. The runner
// links no harness code, yet refuses a misspelt section as wabench does: so this table, and
// nothing else below the harness, names the simulator's sections. The generic JSON mapping
// (json_fields.cpp) names none. The keys inside the simulator's sections the runner checks
// against the committed JSON Schema that wabench writes from its field lists.
#include "robot/config/json_fields.hpp"
#include "robot/config/json_schema.hpp"

namespace wabench::config {
namespace {

// In the order the error message lists them, with who reads each.
constexpr const char* kSections[] = {
    "description",     // both programs: free text
    "schema_version",  // both programs
    "scene",           // wabench: the simulated set-up, and the truth of a robot run's metrics
    "controller",      // both programs: controller::ControllerParams (controller_config.hpp)
    "sensor",          // wabench: the sensor model between the physics and the controller
    "trial",           // wabench: seed, settling, the objects of a trial
    "runner",          // the UR5e runner: runner::RunnerParams
    "twin",            // wabench twin: the tolerances of a run against its simulated twin
};

}  // namespace

void check_trial_config_sections(const nlohmann::json& config, const std::string& where) {
  if (!config.is_object()) throw ConfigError(where + ": a trial config must be a JSON object");
  for (const auto& item : config.items()) {
    bool known = false;
    for (const char* k : kSections) known = known || item.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : kSections) list += (list.empty() ? "" : ", ") + std::string(k);
      throw ConfigError("unknown key " + item.key() + " in " + where + " (known: " + list + ")");
    }
  }
}

void check_trial_config_schema(const nlohmann::json& config, const std::string& where) {
  static const nlohmann::json schema = nlohmann::json::parse(trial_config_schema_text());
  check_trial_config_sections(config, where);
  check_against_schema(config, schema, where);
}

}  // namespace wabench::config
