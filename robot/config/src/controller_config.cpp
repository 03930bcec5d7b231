#include "robot/config/controller_config.hpp"

namespace wabench::config {

nlohmann::json to_json(const controller::ControllerParams& params) {
  return write_section(params);
}

controller::ControllerParams controller_params_from_json(const nlohmann::json& j) {
  return read_section<controller::ControllerParams>(j, "controller");
}

}  // namespace wabench::config
