#include "harness/trial/trial_config.hpp"

#include "robot/config/controller_config.hpp"

namespace wabench::harness {
namespace {

template <typename V>
void visit_trial(V& v, TrialParams& p) {
  v("seed", p.seed);
  v("max_time_s", p.max_time_s);
  v("settle_time_s", p.settle_time_s);
  v("command_latency_cycles", p.command_latency_cycles);
  v("objects", p.objects);
}

void validate_trial(const TrialParams& t) {
  const auto bad = [](const std::string& field, const std::string& value, const char* expected) {
    throw config::ConfigError("invalid value at trial." + field + ": got " + value + ", expected " +
                              expected);
  };
  if (!(t.max_time_s > 0.0)) bad("max_time_s", std::to_string(t.max_time_s), "a time > 0");
  if (!(t.settle_time_s >= 0.0)) bad("settle_time_s", std::to_string(t.settle_time_s), ">= 0");
  if (t.command_latency_cycles < 0 || t.command_latency_cycles > 50)
    bad("command_latency_cycles", std::to_string(t.command_latency_cycles), "0-50 cycles");
  for (std::size_t i = 0; i < t.objects.size(); ++i)
    if (!(t.objects[i].mass_kg > 0.0))
      bad("objects[" + std::to_string(i) + "].mass_kg", std::to_string(t.objects[i].mass_kg),
          "> 0");
}

nlohmann::json as_json(double v) {
  return v;
}
nlohmann::json as_json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// A scene value the controller decides on the robot too (where the task starts, the grip force
// it commands): the scene takes the controller's; a scene key that says otherwise is an error.
template <typename T>
void take_from_controller(const nlohmann::json& j, const char* scene_key, T& scene_value,
                          const T& controller_value, const char* controller_path) {
  const bool given = j.contains("scene") && j.at("scene").contains(scene_key);
  if (given && scene_value != controller_value) {
    throw config::ConfigError("invalid value at scene." + std::string(scene_key) + ": got " +
                              as_json(scene_value).dump() + ", expected " + controller_path +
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
  if (j.contains("scene")) {
    config::JsonReader reader(j.at("scene"), "scene");
    visit(reader, c.scene);
    reader.finish();
  }
  c.controller =
      config::controller_params_from_json(j.value("controller", nlohmann::json::object()));
  take_from_controller(j, "grip_force_N", c.scene.grip_force_N, c.controller.gripper.grip_force_N,
                       "controller.gripper.grip_force_N");
  take_from_controller(j, "start_tcp_position_base_m", c.scene.start_tcp_position_base_m,
                       c.controller.task.waypoints.start_m, "controller.task.waypoints.start_m");
  // One control period: the world steps what the controller steps (not a scene key).
  c.scene.control_period_s = c.controller.safety.nominal_period_s;
  try {
    c.scene.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw config::ConfigError(what + (what.find("control_period_s") != std::string::npos
                                          ? " (in scene; control_period_s is "
                                            "controller.safety.nominal_period_s)"
                                          : " (in scene)"));
  }
  c.sensor = sensor_params_from_json(j.value("sensor", nlohmann::json::object()));
  if (j.contains("trial")) {
    config::JsonReader reader(j.at("trial"), "trial");
    visit_trial(reader, c.trial);
    reader.finish();
  }
  validate_trial(c.trial);
  if (static_cast<int>(c.trial.objects.size()) > c.controller.placement.layers)
    throw config::ConfigError("trial.objects lists " + std::to_string(c.trial.objects.size()) +
                              " objects for controller.placement.layers = " +
                              std::to_string(c.controller.placement.layers));
  if (j.contains("runner")) {
    if (!j.at("runner").is_object()) throw config::ConfigError("runner: expected an object");
    c.runner = j.at("runner");
  }
  return c;
}

nlohmann::json to_json(const TrialConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  j["description"] = c.description;
  {
    nlohmann::json scene = nlohmann::json::object();
    config::JsonWriter writer(scene);
    visit(writer, const_cast<WorldParams&>(c.scene));  // the writer only reads
    // The controller's values (take_from_controller): written once, so an axis over the
    // controller's field does not contradict a copy in the scene.
    scene.erase("grip_force_N");
    scene.erase("start_tcp_position_base_m");
    j["scene"] = scene;
  }
  j["controller"] = config::to_json(c.controller);
  j["sensor"] = to_json(c.sensor);
  {
    nlohmann::json trial = nlohmann::json::object();
    config::JsonWriter writer(trial);
    visit_trial(writer, const_cast<TrialParams&>(c.trial));
    j["trial"] = trial;
  }
  j["runner"] = c.runner;
  return j;
}

nlohmann::json resolve_trial_config(const nlohmann::json& j) {
  return to_json(trial_config_from_json(j));
}

}  // namespace wabench::harness
