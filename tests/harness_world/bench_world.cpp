// Speed of the Bullet world on one core: physics steps per second and real-time factor for
// (a) the bare arm, (b) arm and gripper, (b2) the same with a block resting on the table (a
// trial's free phases), (c) a gripped off-centre payload in transport, at the
// 1 ms / 50-iteration baseline and at 2 ms / 40 iterations with articulated warm starting, in
// both arm modes. Runs are interleaved across configurations (so drift of a shared machine hits
// all alike) and the median of the runs is printed, with the payload's slip in the pads over the
// timed transport as a sanity figure. A row per scene uses WorldParams::defaults() unchanged: the
// shipped configuration, whatever its defaults are.
//
// Usage: bench_world [runs (default 5)] [simulated seconds per run (default 2)]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "harness/world/world.hpp"

namespace {

using wabench::harness::ArmMode;
using wabench::harness::PayloadStart;
using wabench::harness::Vector6d;
using wabench::harness::World;
using wabench::harness::WorldParams;

enum class Scene { kArm, kArmGripper, kResting, kTransport };

struct Config {
  Scene scene;
  bool defaults;  // WorldParams::defaults() as shipped; the four fields below unused
  bool sleep;     // WorldParams::sleep_resting_payloads
  ArmMode mode;
  double dt_s;
  int iterations;
  bool warm_starting;
  std::string label;
  std::vector<double> steps_per_s;
  std::vector<double> real_time_factor;
  double slip_m = 0.0;
};

WorldParams params_for(const Config& c) {
  WorldParams p = WorldParams::defaults();
  if (!c.defaults) {
    p.arm_mode = c.mode;
    p.physics_dt_s = c.dt_s;
    p.solver_iterations = c.iterations;
    p.articulated_warm_starting = c.warm_starting;
  }
  p.sleep_resting_payloads = c.sleep;
  p.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.50, 0.25);
  p.gripper_enabled = c.scene != Scene::kArm;
  if (c.scene == Scene::kResting) {
    p.payload.start = PayloadStart::kOnTable;  // the free phases of a trial: a block at rest
    p.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  }
  if (c.scene == Scene::kTransport) {
    p.payload.start = PayloadStart::kInGripper;
    p.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  }
  return p;
}

// A transport-like motion: 0.2 m/s, turning the direction every 0.5 s, with a slow yaw.
Vector6d twist_at(double t_s) {
  const int leg = static_cast<int>(t_s / 0.5) % 4;
  Vector6d v = Vector6d::Zero();
  const double speed = 0.2;
  if (leg == 0) v[0] = speed;
  if (leg == 1) v[1] = speed;
  if (leg == 2) v[0] = -speed;
  if (leg == 3) v[1] = -speed;
  v[5] = (leg % 2 == 0) ? 0.2 : -0.2;
  return v;
}

void run_once(Config& c, double seconds) {
  World world(params_for(c));
  const int settle_ticks = 150;  // grasp and settle, untimed
  for (int i = 0; i < settle_ticks; ++i) world.step_control();
  const int ticks = static_cast<int>(seconds / world.params().control_period_s);
  const int steps_per_tick =
      static_cast<int>(std::lround(world.params().control_period_s / world.params().physics_dt_s));
  const Eigen::Vector3d p0 = world.truth().payload_truth().T_pads_block.translation();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < ticks; ++i) {
    world.set_speedl(twist_at(i * world.params().control_period_s), 2.0);
    world.step_control();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.steps_per_s.push_back(static_cast<double>(ticks * steps_per_tick) / wall_s);
  c.real_time_factor.push_back(seconds / wall_s);
  if (c.scene == Scene::kTransport) {  // the block in the pads (b2's rests on the table)
    c.slip_m =
        std::max(c.slip_m, (world.truth().payload_truth().T_pads_block.translation() - p0).norm());
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const double seconds = argc > 2 ? std::max(0.1, std::atof(argv[2])) : 2.0;
  std::vector<Config> configs;
  const struct {
    Scene scene;
    const char* name;
  } scenes[] = {{Scene::kArm, "(a) arm"},
                {Scene::kArmGripper, "(b) arm + gripper"},
                {Scene::kResting, "(b2) arm + gripper, block on the table"},
                {Scene::kTransport, "(c) gripped payload, transport"}};
  const struct {
    ArmMode mode;
    const char* name;
  } modes[] = {{ArmMode::kMultibody, "multibody"}, {ArmMode::kKinematic, "kinematic"}};
  const struct {
    double dt_s;
    int iterations;
    bool warm;
    const char* name;
  } settings[] = {{0.001, 50, false, "1 ms / 50 it"}, {0.002, 40, true, "2 ms / 40 it + warm"}};
  for (const auto& s : scenes) {
    configs.push_back({s.scene,
                       true,
                       true,
                       ArmMode::kKinematic,
                       0.0,
                       0,
                       false,
                       std::string(s.name) + " | WorldParams defaults",
                       {},
                       {},
                       0.0});
    if (s.scene == Scene::kResting) {  // the same without the resting block's sleep
      configs.push_back(configs.back());
      configs.back().sleep = false;
      configs.back().label = std::string(s.name) + " | defaults, no sleep";
    }
    for (const auto& m : modes) {
      for (const auto& st : settings) {
        configs.push_back({s.scene,
                           false,
                           true,
                           m.mode,
                           st.dt_s,
                           st.iterations,
                           st.warm,
                           std::string(s.name) + " | " + m.name + " | " + st.name,
                           {},
                           {},
                           0.0});
      }
    }
  }
  for (int r = 0; r < runs; ++r) {
    for (Config& c : configs) run_once(c, seconds);
  }
  std::printf("median of %d interleaved runs, %.1f s simulated each, one core\n", runs, seconds);
  std::printf("%-62s %12s %10s %12s\n", "scene | arm mode | physics", "steps/s", "x realtime",
              "slip [mm]");
  for (const Config& c : configs) {
    std::printf("%-62s %12.0f %10.1f %12.4f\n", c.label.c_str(), median(c.steps_per_s),
                median(c.real_time_factor), c.slip_m * 1e3);
  }
  return 0;
}
