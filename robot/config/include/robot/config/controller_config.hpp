#pragma once
/// JSON form of the controller's parameters, shared by wabench and the UR5e runner. The
/// control code never includes this: it sees only controller::ControllerParams.

#include <nlohmann/json.hpp>
#include <string>

#include "controller/params.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::config {

/// All parameters as JSON (every field, defaults included).
nlohmann::json to_json(const controller::ControllerParams& params);

/// Parameters from a JSON object: keys left out keep their defaults, unknown keys and bad values
/// are a ConfigError naming "controller.<key>"; the result is validated (ConfigError likewise).
controller::ControllerParams controller_params_from_json(const nlohmann::json& j);

}  // namespace wabench::config
