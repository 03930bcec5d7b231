// wabench identify-tool: the tool's mass and CoM (controller.tool) from the CoM window's motion
// with the gripper empty, on the simulated UR5e of a trial config; the snippet to paste, its std
// and the simulation's truth.
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "controller/tool_identification.hpp"
#include "harness/trial/simulated_ur5e.hpp"
#include "harness/trial/trial.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/config/tool_identification.hpp"
#include "robot/trace/run_files.hpp"

namespace wabench::apps {
namespace {

namespace hs = harness;
namespace ctl = controller;
using nlohmann::json;

// The gripper beyond the sensor in the simulation (body and open pads): mass and CoM, sensor
// frame, at the start pose.
void simulated_tool(const hs::TrialConfig& config, double& mass_kg, ctl::Vec3& com_sensor_m) {
  hs::SimulatedUr5e sim(config);
  const Eigen::Isometry3d T_base_sensor = sim.world().sensor_pose_base();
  mass_kg = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const hs::MassPoint& p : sim.world().truth().gripper_mass_points()) {
    mass_kg += p.mass_kg;
    moment += p.mass_kg * p.com_base_m;
  }
  com_sensor_m = T_base_sensor.inverse() * (moment / mass_kg);
}

class IdentifyToolCommand final : public Command {
 public:
  explicit IdentifyToolCommand(CLI::App& app)
      : Command(app, "identify-tool",
                "identify the tool (controller.tool mass and CoM) by the CoM window's motion, "
                "gripper empty, in simulation") {
    command_->add_option("config", config_path_, "trial config (JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    config::add_tool_id_options(*command_, params_);
    command_->add_option("--seed", seed_, "sensor-noise seed (overrides trial.seed)");
    command_->add_option("--out", out_path_, "write the result (JSON) here as well");
    command_->add_option("--trace", trace_path_, "trace.csv of the motion");
  }

  int run() override {
    const json j = config::read_json_file(config_path_);
    hs::TrialConfig config = hs::trial_config_from_json(j);
    if (command_->count("--seed") != 0) config.trial.seed = seed_;
    for (const auto& [option, path] : {std::pair{"--out", out_path_}, {"--trace", trace_path_}})
      if (!path.empty() && std::filesystem::exists(path))
        throw config::ConfigError(std::string(option) + " " + path +
                                  " exists; it is never overwritten");
    ctl::ToolIdentifier identifier(config.controller, params_);
    const hs::TrialResult r = hs::run_trial(config, identifier, trace_path_);
    const ctl::ToolEstimate& e = identifier.estimate();
    if (identifier.stage() != ctl::ToolIdStage::kDone || !e.valid)
      throw std::runtime_error("the identification did not finish (" +
                               std::string(ctl::tool_id_stage_name(identifier.stage())) +
                               ", status " + r.status + ")");
    json result = config::tool_snippet(e, params_);
    double mass_kg = 0.0;
    ctl::Vec3 com = ctl::Vec3::Zero();
    simulated_tool(config, mass_kg, com);
    result["simulation"] = {{"mass_kg", mass_kg},
                            {"com_sensor_m", {com.x(), com.y(), com.z()}},
                            {"mass_error_kg", e.mass_kg - mass_kg},
                            {"com_error_sensor_m",
                             {e.com_sensor_m.x() - com.x(), e.com_sensor_m.y() - com.y(),
                              e.com_sensor_m.z() - com.z()}},
                            {"seed", config.trial.seed}};
    const std::string text = result.dump(2);
    std::printf("%s\n", text.c_str());
    if (!out_path_.empty()) trace::write_json_atomic(out_path_, result);
    return 0;
  }

 private:
  std::string config_path_;
  std::string out_path_;
  std::string trace_path_;
  std::uint64_t seed_ = 0;
  ctl::ToolIdentificationParams params_;
};

}  // namespace

std::unique_ptr<Command> make_identify_tool_command(CLI::App& app) {
  return std::make_unique<IdentifyToolCommand>(app);
}

}  // namespace wabench::apps
