#pragma once
/// The simulated UR5e of a trial config, shared by `wabench run` and `wabench serve`: the Bullet
/// world with the first block on the table and the TCP at the start waypoint, the sensor model
/// seeded with trial.seed, and the further blocks of a stacking trial. run_trial() drives it
/// directly; the virtual UR5e's BulletBackend serves the same object over RTDE, so both see the
/// same robot, bit for bit, given the same commands.
///
/// Throws std::invalid_argument from the constructor for a scene the world cannot build. Not
/// thread-safe and not real-time safe (Bullet allocates); deterministic.

#include <memory>
#include <vector>

#include "controller/controller.hpp"
#include "harness/sensor/sensor_model.hpp"
#include "harness/trial/trial_config.hpp"
#include "harness/world/world.hpp"

namespace wabench::harness {

class SimulatedUr5e {
 public:
  /// World and sensor of `config`: scene.payload replaced by trial.objects[0] where listed,
  /// placed on the table; sensor seed = trial.seed.
  explicit SimulatedUr5e(const TrialConfig& config);

  /// What the robot reports now, through the sensor model, into `in`. Draws noise and advances
  /// drift and latency: call it once per control cycle. truth() then holds the physics' values.
  void sense(controller::ControllerInput& in);
  /// The physics' values of the last sense().
  const SensorTruth& truth() const { return truth_; }

  /// Spawns the block of stacking layer `layer` at the pick location and returns its payload id.
  /// It takes trial.objects[layer] where listed; beyond the list the last block used repeats
  /// (its mass, CoM offset and grasp point), as run_trial always did.
  int add_layer_object(int layer);

  World& world() { return *world_; }
  const World& world() const { return *world_; }
  /// The scene as built (payload on the table, TCP at the start waypoint, the last layer's
  /// block in `payload`).
  const WorldParams& scene() const { return scene_; }

 private:
  void apply_object(int layer);

  std::vector<LayerObject> objects_;
  WorldParams scene_;
  std::unique_ptr<World> world_;
  SensorModel sensor_;
  SensorTruth truth_;
};

}  // namespace wabench::harness
