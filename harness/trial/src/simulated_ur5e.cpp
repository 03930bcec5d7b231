#include "harness/trial/simulated_ur5e.hpp"

namespace wabench::harness {
namespace {

WorldParams trial_scene(const TrialConfig& config) {
  WorldParams scene = config.scene;
  scene.payload.start = PayloadStart::kOnTable;
  scene.start_tcp_position_base_m = config.controller.task.waypoints.start_m;
  scene.grip_force_N = config.controller.gripper.grip_force_N;
  return scene;
}

SensorParams seeded(const TrialConfig& config) {
  SensorParams p = config.sensor;
  p.seed = config.trial.seed;
  return p;
}

controller::Vec6 pose_of(const Eigen::Isometry3d& T) {
  controller::Vec6 pose;
  pose << T.translation(), controller::rotvec_from_rotation(T.rotation());
  return pose;
}

}  // namespace

SimulatedUr5e::SimulatedUr5e(const TrialConfig& config)
    : objects_(config.trial.objects), scene_(trial_scene(config)), sensor_(seeded(config)) {
  apply_object(0);
  world_ = std::make_unique<World>(scene_);
}

void SimulatedUr5e::apply_object(int layer) {
  // scene_.payload keeps the last object applied, so layers beyond the list repeat it.
  if (layer < static_cast<int>(objects_.size())) {
    const LayerObject& o = objects_[static_cast<std::size_t>(layer)];
    scene_.payload.mass_kg = o.mass_kg;
    scene_.payload.com_offset_block_m = o.com_offset_block_m;
    scene_.payload.grasp_point_m = o.grasp_point_m;
  }
}

int SimulatedUr5e::add_layer_object(int layer) {
  apply_object(layer);
  return world_->add_payload(scene_.payload);
}

void SimulatedUr5e::sense(controller::ControllerInput& in) {
  const World& w = *world_;
  truth_.timestamp_s = w.time_s();
  truth_.q_rad = w.q_rad();
  truth_.qd_rad_per_s = w.qd_rad_per_s();
  truth_.tcp_pose_base = pose_of(w.tcp_pose_base());
  truth_.tcp_speed_base = w.tcp_twist_base();
  truth_.wrench_sensor = w.wrench_sensor();
  truth_.specific_force_sensor = w.specific_force_sensor();
  const GripperState g = w.gripper_state();
  truth_.gripper.width_m = g.width_m;
  truth_.gripper.moving = g.moving;
  truth_.gripper.object_detected = g.object_detected;
  sensor_.sample(truth_, in);
}

}  // namespace wabench::harness
