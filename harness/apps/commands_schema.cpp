// wabench schema: the JSON Schema of a trial config (every section's keys, types and ranges), as
// committed in robot/config/trial_config.schema.json for the UR5e runner; with a config, checks
// it against the schema and then as wabench reads it.
#include <iostream>

#include "command.hpp"
#include "harness/hardware/config_schema.hpp"
#include "harness/trial/trial_config.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/config/json_schema.hpp"

namespace wabench::apps {
namespace {

class SchemaCommand final : public Command {
 public:
  explicit SchemaCommand(CLI::App& app)
      : Command(app, "schema",
                "print the trial config's JSON Schema, or check a trial config against it") {
    command_
        ->add_option("--check", config_path_,
                     "check this trial config against the schema and as wabench reads it "
                     "(exit 2 naming the key)")
        ->check(CLI::ExistingFile);
  }

  int run() override {
    const nlohmann::json schema = harness::trial_config_schema();
    if (config_path_.empty()) {
      std::cout << schema.dump(2) << "\n";
      return 0;
    }
    const nlohmann::json j = config::read_json_file(config_path_);
    config::check_against_schema(j, schema, config_path_);
    harness::trial_config_from_json(j);
    std::cout << config_path_ << ": a valid trial config\n";
    return 0;
  }

 private:
  std::string config_path_;
};

}  // namespace

std::unique_ptr<Command> make_schema_command(CLI::App& app) {
  return std::make_unique<SchemaCommand>(app);
}

}  // namespace wabench::apps
