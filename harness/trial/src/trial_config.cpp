#include "harness/trial/trial_config.hpp"

#include "robot/config/controller_config.hpp"

namespace wabench::harness {

void TrialParams::validate() const {
  fields::validate_fields(*this, "trial");
}

void TwinTolerances::validate() const {
  fields::validate_fields(*this, "twin.tolerances");
}

namespace {

nlohmann::json as_json(double v) {
  return v;
}
nlohmann::json as_json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// Scene values the controller decides on the robot too: the scene takes the controller's; a
// scene key that says otherwise is an error. The resolved form writes them once, under the
// controller, so an axis over the controller's field does not contradict a copy in the scene.
struct ControllerOwned {
  const char* scene_key;
  const char* controller_path;
  const char* what;  // for the sweep's error
};
constexpr ControllerOwned kGripForce{"grip_force_N", "controller.gripper.grip_force_N",
                                     "grips with the controller's force"};
constexpr ControllerOwned kStartPosition{"start_tcp_position_base_m",
                                         "controller.task.waypoints.start_m",
                                         "starts where the controller's task starts"};
constexpr const ControllerOwned* kControllerOwned[] = {&kGripForce, &kStartPosition};

template <typename T>
void take_from_controller(const nlohmann::json& j, const ControllerOwned& owned, T& scene_value,
                          const T& controller_value) {
  const bool given = j.contains("scene") && j.at("scene").contains(owned.scene_key);
  if (given && scene_value != controller_value) {
    throw config::ConfigError("invalid value at scene." + std::string(owned.scene_key) + ": got " +
                              as_json(scene_value).dump() + ", expected " + owned.controller_path +
                              " = " + as_json(controller_value).dump() +
                              " (the simulated robot takes it from the controller; leave it out)");
  }
  scene_value = controller_value;
}

}  // namespace

TrialConfig trial_config_from_json(const nlohmann::json& j) {
  config::check_trial_config_sections(j, "the trial config");
  TrialConfig c;
  if (j.contains("description")) {
    if (!j.at("description").is_string())
      throw config::ConfigError("invalid value at description: got " + j.at("description").dump() +
                                ", expected a string");
    c.description = j.at("description").get<std::string>();
  }
  if (j.contains("scene")) config::read_fields(j.at("scene"), "scene", c.scene);
  c.controller =
      config::controller_params_from_json(j.value("controller", nlohmann::json::object()));
  take_from_controller(j, kGripForce, c.scene.grip_force_N, c.controller.gripper.grip_force_N);
  take_from_controller(j, kStartPosition, c.scene.start_tcp_position_base_m,
                       c.controller.task.waypoints.start_m);
  // One control period: the world steps what the controller steps (not a scene key).
  c.scene.control_period_s = c.controller.safety.nominal_period_s;
  config::validate_section(c.scene);
  c.sensor = sensor_params_from_json(j.value("sensor", nlohmann::json::object()));
  if (j.contains("trial")) c.trial = config::read_section<TrialParams>(j.at("trial"), "trial");
  if (static_cast<int>(c.trial.objects.size()) > c.controller.placement.layers)
    throw config::ConfigError("trial.objects lists " + std::to_string(c.trial.objects.size()) +
                              " objects for controller.placement.layers = " +
                              std::to_string(c.controller.placement.layers));
  if (j.contains("runner")) {
    if (!j.at("runner").is_object()) throw config::ConfigError("runner: expected an object");
    c.runner = j.at("runner");
  }
  if (j.contains("twin")) c.twin = config::read_section<TwinParams>(j.at("twin"), "twin");
  return c;
}

nlohmann::json to_json(const TrialConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  j["description"] = c.description;
  {
    nlohmann::json scene = config::write_section(c.scene);
    for (const ControllerOwned* owned : kControllerOwned) scene.erase(owned->scene_key);
    j["scene"] = scene;
  }
  j["controller"] = config::to_json(c.controller);
  j["sensor"] = to_json(c.sensor);
  j["trial"] = config::write_section(c.trial);
  j["runner"] = c.runner;
  j["twin"] = config::write_section(c.twin);
  return j;
}

nlohmann::json resolve_trial_config(const nlohmann::json& j) {
  return to_json(trial_config_from_json(j));
}

const TrialConfigPaths& trial_config_paths() {
  static const TrialConfigPaths paths = [] {
    TrialConfigPaths p;
    p.presets = {"sensor.preset"};
    for (const ControllerOwned* owned : kControllerOwned) {
      p.refused.emplace_back("scene." + std::string(owned->scene_key),
                             std::string("is the controller's: sweep ") + owned->controller_path +
                                 " (the simulated robot " + owned->what + ")");
    }
    p.refused.emplace_back("description",
                           "is a label and changes no trial: describe the sweep in its own "
                           "\"description\"");
    p.refused.emplace_back("schema_version", "is the config format's version, not a setting");
    p.refused.emplace_back("twin",
                           "compares a recorded run with its simulated twin (wabench twin) and "
                           "changes no trial");
    p.refused.emplace_back("runner",
                           "is read by ur5e_rtde_runner on the robot, not by a simulated trial, "
                           "so an axis over it would change nothing: sweep the controller's "
                           "fields (controller.*) instead");
    p.missing_hints.emplace_back(
        "trial.objects",
        "an axis sets the objects the base lists: list them in the base's trial.objects "
        "(\"objects\": [{}, {}] gives two at the defaults), or sweep trial.objects whole with "
        "arrays of objects");
    return p;
  }();
  return paths;
}

}  // namespace wabench::harness
