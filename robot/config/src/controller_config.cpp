#include "robot/config/controller_config.hpp"

namespace wabench::config {

nlohmann::json to_json(const controller::ControllerParams& params) {
  nlohmann::json j = nlohmann::json::object();
  JsonWriter writer(j);
  // The writer only reads the struct; visit() takes it non-const to serve the reader too.
  visit(writer, const_cast<controller::ControllerParams&>(params));
  return j;
}

controller::ControllerParams controller_params_from_json(const nlohmann::json& j,
                                                         const std::string& path) {
  controller::ControllerParams params;
  JsonReader reader(j, path);
  visit(reader, params);
  reader.finish();
  try {
    params.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string(e.what()) + " (in " + path + ")");
  }
  return params;
}

}  // namespace wabench::config
