#pragma once
// Building the world, one named step each, in the order World's constructor calls them: the URDF
// tree and its Bullet frames, the Bullet world, the arm multibody (and in kinematic mode the
// gripper's own multibody), the sensor and TCP frames, the start pose, the pads' start, the
// views, the colliders, the motors, the table and bar; payload spawn. Each step throws
// std::invalid_argument naming what is wrong (URDF structure, unreachable start pose).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "world_state.hpp"

namespace wabench::harness::detail {

// What the build steps pass on to each other (tree body indices, the bodies' principal inertia).
struct BuildPlan {
  std::vector<Eigen::Vector3d> inertia_diag;  // per tree body, principal, about the CoM
  std::array<int, robot::kNumJoints> arm_bodies{};
  int n_bodies = 0;
  int wrist3_body = -1;
  int gripper_body = -1;
  std::array<int, 2> pad_bodies{{-1, -1}};
  int arm_last_body = -1;  // last tree body of the arm multibody
  bool kinematic = false;  // ArmMode::kKinematic
  int grip_root = 0;       // tree body of the gripper multibody's base
  btMultiBody* arm_mb = nullptr;
  btMultiBody* grip_mb = nullptr;  // the arm's in multibody mode
  double pad_start_m = 0.0;        // pad joint position at the start
  int grip_link(int body) const { return body - grip_root - 1; }
};

// The URDF tree, each body's CoM frame with principal axes, and where the arm's and gripper's
// parts are; checks the structure the world relies on.
BuildPlan load_bodies(WorldState& m, const WorldParams& params);
// The Bullet world with its pools, solver settings and gravity.
void create_bullet_world(WorldState& m, const WorldParams& params);
// The arm multibody (world frame = UR base frame), added to the world.
void add_arm(WorldState& m, BuildPlan& plan);
// Kinematic mode with the gripper: the gripper as a multibody of its own (split).
void add_split_gripper(WorldState& m, BuildPlan& plan);
// Sensor and TCP frames, the links beyond the sensor, the pads' stroke; the joint feedback.
void locate_tool_frames(WorldState& m, const BuildPlan& plan, const WorldParams& params);
// The start pose from the analytic IK: the servo's setpoint and the arm's joints.
void set_start_pose(WorldState& m, const BuildPlan& plan, const WorldParams& params);
// The pads' start (near the block when it starts in the gripper).
void set_pad_start(WorldState& m, BuildPlan& plan, const WorldParams& params);
// The kinematics views and the multibodies' collider poses at the start.
void attach_views(WorldState& m, const BuildPlan& plan);
// One collider per body with a shape (the kinematic arm's every body); the gripper's objects.
void add_colliders(WorldState& m, const BuildPlan& plan, const WorldParams& params);
// Multibody mode: UR-like joint servo motors with the UR5e torque limits.
void add_arm_motors(WorldState& m, const BuildPlan& plan, const WorldParams& params);
// The pads' force-limited motors, joint limits and the gear that couples them.
void add_gripper_motors(WorldState& m, const BuildPlan& plan, const WorldParams& params);
// Table and bar: static boxes.
void add_statics(WorldState& m, const WorldParams& params);
// The sensor's state before the first step: bodies beyond it, flange, accelerometer at rest.
void init_sensor(WorldState& m, const WorldParams& params);
// Spawns a payload (see World::add_payload); returns its id.
int spawn_payload(WorldState& m, const WorldParams& params, const PayloadSpec& spec);

}  // namespace wabench::harness::detail
