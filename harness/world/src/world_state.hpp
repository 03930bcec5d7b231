#pragma once
// What the world's units share: the Bullet objects, the indices of the arm's and the gripper's
// parts, and the state the step pipeline and the contact modes carry from step to step. Private
// to harness/world; World owns one WorldState and WorldTruth reads it. The small helpers here run
// every physics step and stay inline.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointFeedback.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "harness/world/world.hpp"
#include "robot/model/ur5e_kinematics.hpp"
#include "urdf_tree.hpp"

namespace wabench::harness::detail {

// A pad faster than this counts as moving [m/s].
constexpr double kPadMovingSpeed = 1e-3;
// resting_on_support: at rest when a payload moved less than this [m], [rad] since a pose
// snapshot kRestWindow to 2 kRestWindow old [s] (before two snapshots: below these speeds
// [m/s], [rad/s]). Displacement, not velocity: a box resting on an equally wide box can report a
// steady phantom angular velocity from the contact solver while its pose stays fixed.
constexpr double kRestDisplacement = 1e-3;
constexpr double kRestRotation = 0.01;
constexpr double kRestWindow = 0.5;
constexpr double kRestSpeed = 5e-3;
constexpr double kRestAngularSpeed = 0.05;
// A payload moving slower than this [m/s], [rad/s] counts as still (a resting payload's sleep,
// a carried payload moving with the gripper).
constexpr double kSleepSpeed = 1e-3;
constexpr double kSleepAngularSpeed = 5e-3;

inline btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
inline Eigen::Vector3d to_eigen(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}
inline btQuaternion to_bt_quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
inline btTransform to_bt(const Eigen::Isometry3d& T) {
  return btTransform(to_bt_quat(T.linear()), to_bt(T.translation()));
}
inline Eigen::Isometry3d to_eigen(const btTransform& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& B = T.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = B[r][c];
  }
  out.translation() = to_eigen(T.getOrigin());
  return out;
}

// One rigid body of the world as seen by the wrench computation.
struct BodyState {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_com = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_m_per_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_rad_per_s = Eigen::Vector3d::Zero();
};

// What acts on a body besides gravity g over a step from `before` to `now` (rate of momentum
// change): force, and torque about its CoM with the inertia (principal, CoM axes) at `before`.
struct NetLoad {
  Eigen::Vector3d force_N;
  Eigen::Vector3d torque_com_Nm;
};
inline NetLoad net_load(const BodyState& before, const BodyState& now, double mass_kg,
                        const Eigen::Vector3d& inertia_diag, const Eigen::Vector3d& g,
                        double dt_s) {
  const Eigen::Matrix3d I_world =
      before.R_world_com * inertia_diag.asDiagonal() * before.R_world_com.transpose();
  const Eigen::Vector3d w = before.omega_rad_per_s;
  return {mass_kg * ((now.v_m_per_s - before.v_m_per_s) / dt_s - g),
          I_world * (now.omega_rad_per_s - w) / dt_s + w.cross(I_world * w)};
}

// A rigid body's CoM frame, velocity and angular velocity (a payload).
inline BodyState rigid_body_state(const btRigidBody& body) {
  BodyState s;
  const Eigen::Isometry3d T = to_eigen(body.getWorldTransform());
  s.com_m = T.translation();
  s.R_world_com = T.linear();
  s.v_m_per_s = to_eigen(body.getLinearVelocity());
  s.omega_rad_per_s = to_eigen(body.getAngularVelocity());
  return s;
}

// Kinematics of one btMultiBody: Bullet link k is tree body k + 1 + root_body; link -1 is the
// base. Scratch arrays are sized once, so updates do not allocate.
struct MultiBodyView {
  btMultiBody* mb = nullptr;
  int root_body = 0;
  const std::vector<Eigen::Isometry3d>* T_body_com = nullptr;
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  std::vector<btVector3> omega_local, vel_local;

  void attach(btMultiBody* body, int root, const std::vector<Eigen::Isometry3d>& frames) {
    mb = body;
    root_body = root;
    T_body_com = &frames;
    const int slots = mb->getNumLinks() + 1;  // base and links
    omega_local.resize(static_cast<std::size_t>(slots));
    vel_local.resize(static_cast<std::size_t>(slots));
    update();
  }
  void update() {
    mb->forwardKinematics(world_to_local, local_origin);
    mb->compTreeLinkVelocities(omega_local.data(), vel_local.data());
  }
  int tree_body(int link) const { return link + 1 + root_body; }
  double mass(int link) const { return link < 0 ? mb->getBaseMass() : mb->getLinkMass(link); }
  Eigen::Vector3d inertia(int link) const {
    return to_eigen(link < 0 ? mb->getBaseInertia() : mb->getLinkInertia(link));
  }
  // CoM frame of a link in world, from the last update().
  Eigen::Isometry3d world_com_pose(int link) const {
    const btQuaternion& q = world_to_local[link + 1];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q.w(), -q.x(), -q.y(), -q.z()).normalized().toRotationMatrix();
    T.translation() = to_eigen(local_origin[link + 1]);
    return T;
  }
  Eigen::Isometry3d world_body_pose(int link) const {
    return world_com_pose(link) *
           (*T_body_com)[static_cast<std::size_t>(tree_body(link))].inverse();
  }
  BodyState body_state(int link) const {
    BodyState s;
    const Eigen::Isometry3d T = world_com_pose(link);
    s.com_m = T.translation();
    s.R_world_com = T.linear();
    const int slot = link + 1;
    const std::size_t i = static_cast<std::size_t>(slot);
    s.v_m_per_s = s.R_world_com * to_eigen(vel_local[i]);
    s.omega_rad_per_s = s.R_world_com * to_eigen(omega_local[i]);
    return s;
  }
};

// The dispatcher skips the narrowphase of the stuck payload's pad pairs (rigid_grasp.hpp): their
// manifolds keep the points and impulses they had when the grasp stuck (the payload does not
// move in the pads meanwhile), and the contacts resume from them.
class GraspDispatcher : public btCollisionDispatcher {
 public:
  using btCollisionDispatcher::btCollisionDispatcher;
  const btCollisionObject* stuck = nullptr;
  std::array<const btCollisionObject*, 2> pads{{nullptr, nullptr}};
  bool needsCollision(const btCollisionObject* a, const btCollisionObject* b) override {
    if (stuck && ((a == stuck && (b == pads[0] || b == pads[1])) ||
                  (b == stuck && (a == pads[0] || a == pads[1])))) {
      return false;
    }
    return btCollisionDispatcher::needsCollision(a, b);
  }
};

// One payload, id = index in WorldState::payloads: its body, its block frame relative to its
// CoM frame, its spec, and what the contact modes and resting_on_support track of it.
struct Payload {
  std::unique_ptr<btRigidBody> body;
  Eigen::Isometry3d T_block_com = Eigen::Isometry3d::Identity();
  PayloadSpec spec;
  // Poses at the last two snapshots: `older` is kRestWindow to 2 kRestWindow old.
  Eigen::Isometry3d rest_snapshot_older = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d rest_snapshot_newer = Eigen::Isometry3d::Identity();
  int rest_snapshots = 0;
  Eigen::Vector3d inertia_diag_kg_m2 = Eigen::Vector3d::Zero();  // principal, about the CoM
  double still_s = 0.0;  // how long it has been below the sleep speeds
  bool moved = false;    // ever above them, or near a movable collider, since it was spawned
  bool asleep = false;   // a static object until woken (payload_sleep.hpp)
};

// Sticking grasp held as a rigid attachment (rigid_grasp.hpp): the payload is a static,
// non-responding object moved with the gripper base; its pad contacts keep their points and
// impulses (the warm start when they resume).
struct Stick {
  bool active = false;
  int payload = -1;
  double settle_s = 0.0;                                         // below the entry ratio so far
  Eigen::Isometry3d T_base_com = Eigen::Isometry3d::Identity();  // payload CoM in the base's
  std::array<double, 2> pad_hold_m{{0.0, 0.0}};                  // pad joint positions held
  int flags = 0;                                                 // the payload's collision flags
  BodyState prev;                                                // payload before the step
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();             // pads on the payload, last step
  Eigen::Vector3d torque_com_Nm = Eigen::Vector3d::Zero();       // about its CoM
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();               // its CoM at the step's start
};

// The speedl servo's state (servo.hpp).
struct ArmServo {
  Vector6d q_setpoint_rad = Vector6d::Zero();
  Vector6d qd_setpoint_rad_per_s = Vector6d::Zero();
  Vector6d twist_target_base = Vector6d::Zero();
  Vector6d twist_cmd_base = Vector6d::Zero();
  double accel_m_per_s2 = 1.0;
};

// The gripper servo's state (servo.hpp).
struct GripperServo {
  bool closing = false;
  double pad_setpoint_m = 0.0;
  double pad_setpoint_speed_m_per_s = 0.0;
};

// What the sensor sees (wrench.hpp): per physics step, then the mean over a control period.
struct SensorReading {
  Vector6d wrench_sensor = Vector6d::Zero();
  Eigen::Vector3d specific_force_sensor = Eigen::Vector3d::Zero();
  std::array<double, 2> pad_normal_force_N{};  // last physics step
};

// The Bullet objects. Declared in the order they were as WorldState's own members, so they are
// destroyed in the same order (the world after what is in it goes, before the solver and the
// dispatcher); WorldState's payloads come after them and go first.
struct BulletObjects {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<GraspDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btMultiBody>> multibodies;  // added to the world
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::unique_ptr<btMultiBodyJointFeedback> feedback;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  const btCollisionObject* bar_object = nullptr;
  const btCollisionObject* table_object = nullptr;
};

// The model's bodies: the URDF tree, which links are the arm's and the gripper's parts, the
// sensor and TCP frames, and the gripper's dimensions.
struct BodyLinks {
  UrdfTree tree;
  std::vector<Eigen::Isometry3d> T_body_com;  // per tree body: its Bullet (CoM, principal) frame
  // Arm links index bodies.arm.mb. The gripper's links index bodies.grip->mb: the same multibody in
  // multibody mode; in kinematic mode the gripper is a multibody of its own whose kinematic base
  // (the gripper body) we move with the flange, so contact rows span 8 instead of 14 coordinates.
  std::array<int, robot::kNumJoints> arm_links{};
  int wrist3_link = -1;   // in bodies.arm.mb
  int gripper_link = -1;  // in bodies.grip->mb; -1 is the base there
  bool has_gripper = false;
  std::array<int, 2> pad_links{{-1, -1}};
  int flange_link = -1;  // in bodies.grip->mb: carries the sensor and TCP frames
  Eigen::Isometry3d T_flange_sensor = Eigen::Isometry3d::Identity();  // flange_link's body frame
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_w3com_gripcom = Eigen::Isometry3d::Identity();  // split gripper base pose
  std::vector<int> wrench_links;  // bodies beyond the sensor: gripper body, pads
  std::vector<const btCollisionObject*> gripper_objects;  // colliders of wrench_links
  double pad_upper_m = 0.0;
  double stroke_m = 0.0;           // pad face gap at q = 0
  double pad_mean_radius_m = 0.0;  // rho_bar of the real (URDF) pad face
};

// The arm's and the gripper's multibodies: their kinematics views, motors, the kinematic arm's
// membership of the Bullet world, and the split gripper's base.
struct MultiBodies {
  MultiBodies() = default;
  MultiBodies(const MultiBodies&) = delete;  // grip may point at arm
  MultiBodies& operator=(const MultiBodies&) = delete;

  MultiBodyView arm;
  MultiBodyView grip_own;
  MultiBodyView* grip = &arm;
  bool split = false;
  // the split gripper's base after place_split_gripper: CoM pose, velocity, angular velocity
  Eigen::Isometry3d grip_base_pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d grip_base_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d grip_base_omega = Eigen::Vector3d::Zero();
  // Kinematic arm: its colliders that payloads can touch, and whether the arm multibody is in
  // the Bullet world (arm_membership.hpp).
  std::vector<btMultiBodyLinkCollider*> arm_colliders;
  bool arm_in_world = true;
  std::array<btMultiBodyJointMotor*, robot::kNumJoints> arm_motors{};
  std::array<btMultiBodyJointMotor*, 2> pad_motors{};
};

// The contact modes' and the creep law's state: the rigidly carried grasp, which payload the
// pads hold, how far the creep law has turned it.
struct ContactModes {
  Stick stick;
  int held_payload = -1;         // last physics step
  double creep_angle_rad = 0.0;  // total turned by the creep law
};

struct WorldState {
  BulletObjects bullet;  // first: destroyed last, after the payloads' bodies
  BodyLinks links;
  MultiBodies bodies;
  double next_rest_snapshot_s = kRestWindow;
  std::vector<Payload> payloads;
  ContactModes contact;

  ArmServo servo;
  GripperServo gripper;
  SensorReading sensor;
  double time_s = 0.0;

  std::vector<BodyState> wrench_prev;  // wrench_links before the step
  std::vector<BodyState> wrench_now;
  BodyState flange_prev;

  WorldState() = default;
  WorldState(const WorldState&) = delete;
  WorldState& operator=(const WorldState&) = delete;
  // Takes everything out of the Bullet world before it goes, also when the World constructor
  // threw half-way (the World destructor does not run then).
  ~WorldState() {
    if (!bullet.world) return;
    for (auto& p : payloads) bullet.world->removeRigidBody(p.body.get());
    for (auto& body : bullet.statics) bullet.world->removeRigidBody(body.get());
    for (auto& c : bullet.constraints) bullet.world->removeMultiBodyConstraint(c.get());
    for (auto& c : bullet.colliders) bullet.world->removeCollisionObject(c.get());
    for (auto& body : bullet.multibodies) bullet.world->removeMultiBody(body.get());
  }

  void update_kinematics() {
    if (bodies.arm_in_world) bodies.arm.update();
    if (bodies.split) bodies.grip->update();
  }
  // true sensor and TCP poses in base, from the physics
  Eigen::Isometry3d sensor_pose_base() const {
    return bodies.grip->world_body_pose(links.flange_link) * links.T_flange_sensor;
  }
  Eigen::Isometry3d tcp_pose_base() const {
    return bodies.grip->world_body_pose(links.flange_link) * links.T_flange_tcp;
  }
  // the rigidly carried payload's body, or null
  btRigidBody* stuck_body() const {
    return contact.stick.active
               ? payloads[static_cast<std::size_t>(contact.stick.payload)].body.get()
               : nullptr;
  }
};

// A payload as a static object (the solver and the integrator skip it), or dynamic again.
inline void make_static(btRigidBody& body) {
  body.setMassProps(0.0, btVector3(0.0, 0.0, 0.0));
  body.updateInertiaTensor();
}
inline void make_dynamic(Payload& p) {
  p.body->setMassProps(p.spec.mass_kg, to_bt(p.inertia_diag_kg_m2));
  p.body->updateInertiaTensor();
}

// Whether a collider other than `body` itself (and, unless movable_only, the gripper's), that
// collides with payloads, has its bounding box within `gap_m` of the body's; movable_only:
// static ones (table, bar, sleeping payloads) do not count, the stuck payload does.
bool collider_near(const WorldState& s, const btRigidBody& body, bool movable_only, double gap_m);

}  // namespace wabench::harness::detail
