#include "harness/world/world.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointFeedback.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/number_text.hpp"
#include "harness/analysis/grasp_friction.hpp"
#include "robot/model/ur5e_kinematics.hpp"
#include "urdf_tree.hpp"

namespace wabench::harness {
namespace {

using detail::Body;
using detail::BodyJoint;

// The URDF's names for the parts the world needs.
constexpr const char* kSensorMountJoint = "ft_sensor-gripper_base";
constexpr const char* kSensorLink = "ft_sensor";
constexpr const char* kGripperLink = "gripper_base";
constexpr const char* kTcpLink = "tcp";
constexpr const char* kBaseLink = "base";
constexpr std::array<const char*, 2> kPadLinks{"left_pad", "right_pad"};

// Collision groups: the arm never touches itself (self-collision off), pads touch objects.
constexpr int kGroupArm = 64;
constexpr int kGroupPad = 128;
constexpr int kGroupPayload = 256;
constexpr int kGroupStatic = 512;

// A pad faster than this counts as moving [m/s]; closer than this to fully closed is "no object".
constexpr double kPadMovingSpeed = 1e-3;
constexpr double kPadClosedMargin = 2e-3;
// Pads start this far from the block when the payload starts in the gripper [m].
constexpr double kPadStartGap = 5e-4;
// A payload is held when each pad presses it with more than this [N].
constexpr double kHeldNormalForce = 1.0;
// Creep law: 1 - lambda is floored at this (the rate is capped anyway).
constexpr double kCreepEps = 1e-3;
// resting_on_support: at rest when a payload moved less than this [m], [rad] since a pose
// snapshot kRestWindow to 2 kRestWindow old [s] (before two snapshots: below these speeds
// [m/s], [rad/s]). Displacement, not velocity: a box resting on an equally wide box can report a
// steady phantom angular velocity from the contact solver while its pose stays fixed.
constexpr double kRestDisplacement = 1e-3;
constexpr double kRestRotation = 0.01;
constexpr double kRestWindow = 0.5;
constexpr double kRestSpeed = 5e-3;
constexpr double kRestAngularSpeed = 0.05;
// Sleep of a resting payload: below these speeds [m/s], [rad/s] for kSleepTime [s] with no
// movable collider's bounding box within kWakeDistance [m] of its own;
// it wakes when one comes that close.
constexpr double kSleepSpeed = 1e-3;
constexpr double kSleepAngularSpeed = 5e-3;
constexpr double kSleepTime = 0.5;
// ... or for kSpawnSleepTime [s] when it has not moved since it was spawned at rest
constexpr double kSpawnSleepTime = 0.05;
constexpr double kWakeDistance = 0.01;
// Sticking grasp: it switches to a rigid attachment once its load ratio has stayed below
// kStickEnterShare x the creep onset for kStickSettleTime [s], with the pads still (below
// kPadMovingSpeed), the payload moving with the gripper (below kSleepSpeed, kSleepAngularSpeed
// relative to it) and no other collider near; contacts resume when the ratio
// passes the creep onset, something comes near (kStickGap), or the gripper is commanded.
constexpr double kStickEnterShare = 0.9;
constexpr double kStickSettleTime = 0.05;
// The carried payload's bounding box keeps kStickGap [m] plus its corners' way in
// kStickLookahead [s] from every other collider's (else contacts).
constexpr double kStickGap = 1e-3;
constexpr double kStickLookahead = 0.02;
// A kinematic arm link's collider this near a payload [m] puts the arm back in the Bullet world
// (at 1 m/s the arm moves 2 mm a step).
constexpr double kArmWakeGap = 0.05;
// touching within [m]
constexpr double kTouchDistance = 1e-3;
// The gear constraint's impulse bound is generous; its drift correction is gentle.
constexpr double kGearMaxForce = 1.0e4;
constexpr double kGearErp = 0.1;

btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Eigen::Vector3d to_eigen(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}
btQuaternion to_bt_quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
btTransform to_bt(const Eigen::Isometry3d& T) {
  return btTransform(to_bt_quat(T.linear()), to_bt(T.translation()));
}
Eigen::Isometry3d to_eigen(const btTransform& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& B = T.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = B[r][c];
  }
  out.translation() = to_eigen(T.getOrigin());
  return out;
}

// Principal frame of an inertia tensor: R (columns = principal axes, det +1) and the diagonal.
// An already diagonal tensor keeps its axes, so symmetric bodies keep readable frames.
void principal_axes(const Eigen::Matrix3d& I, Eigen::Matrix3d& R, Eigen::Vector3d& diag) {
  const double off = std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2));
  if (off <= 1e-12 * std::max(I.trace(), 1e-300)) {
    R.setIdentity();
    diag = I.diagonal();
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(I);
  R = solver.eigenvectors();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  diag = solver.eigenvalues();
}

Eigen::Matrix3d box_inertia(double mass_kg, const Eigen::Vector3d& size_m) {
  const Eigen::Vector3d s2 = size_m.cwiseAbs2();
  return Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal() *
         (mass_kg / 12.0);
}

Eigen::Matrix3d point_inertia(double mass_kg, const Eigen::Vector3d& d) {
  return mass_kg * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

std::string value_text(double v) {
  return controller::number_text(v);
}

// A derived limit (0.45 x 0.04 = 0.018000000000000002) to 6 significant digits.
std::string rounded_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) fields::reject("scene." + field, value, expected);
}

// The dispatcher skips the narrowphase of the stuck payload's pad pairs: their manifolds keep the
// points and impulses they had when the grasp stuck (the payload does not move in the pads
// meanwhile), and the contacts resume from them.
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
NetLoad net_load(const BodyState& before, const BodyState& now, double mass_kg,
                 const Eigen::Vector3d& inertia_diag, const Eigen::Vector3d& g, double dt_s) {
  const Eigen::Matrix3d I_world =
      before.R_world_com * inertia_diag.asDiagonal() * before.R_world_com.transpose();
  const Eigen::Vector3d w = before.omega_rad_per_s;
  return {mass_kg * ((now.v_m_per_s - before.v_m_per_s) / dt_s - g),
          I_world * (now.omega_rad_per_s - w) / dt_s + w.cross(I_world * w)};
}

}  // namespace

WorldParams WorldParams::defaults() {
  WorldParams p;
  p.urdf_path = std::string(WABENCH_URDF_DIR) + "/ur5e_2f140.urdf";
  return p;
}

void WorldParams::validate() const {
  fields::validate_fields(*this, "scene");
  // Fields that are not config keys, and checks relating fields.
  if (urdf_path.empty()) fields::reject("scene.urdf_path", "\"\"", "the arm's URDF file");
  require(std::isfinite(control_period_s) && control_period_s >= physics_dt_s, "control_period_s",
          control_period_s,
          "a period >= physics_dt_s (control_period_s is controller.safety.nominal_period_s)");
  const double ratio = control_period_s / physics_dt_s;
  require(std::abs(ratio - std::round(ratio)) < 1e-9, "physics_dt_s", physics_dt_s,
          "a step dividing control_period_s (controller.safety.nominal_period_s = " +
              value_text(control_period_s) + ") into whole steps");
  require(
      std::isfinite(servo_position_gain) && servo_position_gain > 0.0 && servo_position_gain <= 1.0,
      "servo_position_gain", servo_position_gain, "(0, 1]");
  require(!bar_enabled || bar_top_z_m > table_top_z_m, "bar_top_z_m", bar_top_z_m,
          "above scene.table_top_z_m = " + value_text(table_top_z_m));
  for (int i = 0; i < 3; ++i) {
    const double limit = 0.45 * payload.size_m[i];
    require(std::abs(payload.com_offset_block_m[i]) <= limit,
            "payload.com_offset_block_m[" + std::to_string(i) + "]", payload.com_offset_block_m[i],
            "within 90 % of the half extent: |value| <= " + rounded_text(limit) + " m");
  }
  require(std::abs(payload.grasp_point_m) <= 0.5 * payload.size_m.x(), "payload.grasp_point_m",
          payload.grasp_point_m,
          "on the block: |value| <= " + rounded_text(0.5 * payload.size_m.x()) + " m");
  if (!gripper_enabled && payload.start == PayloadStart::kInGripper)
    fields::reject("scene.payload.start", "\"in_gripper\"", "a payload start without the gripper");
}

// ---------------------------------------------------------------------------------------------

namespace {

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

// Sets up the links of mb from tree bodies first..last (parents first), root_body being its base.
void setup_links(btMultiBody& mb, const std::vector<Body>& bodies,
                 const std::vector<Eigen::Isometry3d>& T_body_com,
                 const std::vector<Eigen::Vector3d>& inertia_diag, int root_body, int first,
                 int last) {
  for (int b = first; b <= last; ++b) {
    const Body& body = bodies[static_cast<std::size_t>(b)];
    const int k = b - root_body - 1;
    const int parent_link = body.parent - root_body - 1;
    const Eigen::Isometry3d& T_P_CP = T_body_com[static_cast<std::size_t>(body.parent)];
    const Eigen::Isometry3d& T_B_CB = T_body_com[static_cast<std::size_t>(b)];
    const Eigen::Isometry3d& T_P_J = body.T_parent_body0;
    // Bullet's link frame is the CoM frame: rotation parent -> this at q = 0, the offset from
    // the parent's CoM to the joint (parent axes) and from the joint to this CoM (own axes).
    const Eigen::Matrix3d R_CB_CP =
        (T_P_CP.linear().transpose() * T_P_J.linear() * T_B_CB.linear()).transpose();
    const Eigen::Vector3d e_CP =
        T_P_CP.linear().transpose() * (T_P_J.translation() - T_P_CP.translation());
    const Eigen::Vector3d d_CB = T_B_CB.linear().transpose() * T_B_CB.translation();
    const Eigen::Vector3d axis_CB = T_B_CB.linear().transpose() * body.axis_body;
    const btVector3 inertia = to_bt(inertia_diag[static_cast<std::size_t>(b)]);
    switch (body.joint) {
      case BodyJoint::kRevolute:
        mb.setupRevolute(k, body.mass_kg, inertia, parent_link, to_bt_quat(R_CB_CP), to_bt(axis_CB),
                         to_bt(e_CP), to_bt(d_CB), true);
        break;
      case BodyJoint::kPrismatic:
        mb.setupPrismatic(k, body.mass_kg, inertia, parent_link, to_bt_quat(R_CB_CP),
                          to_bt(axis_CB), to_bt(e_CP), to_bt(d_CB), true);
        break;
      case BodyJoint::kFixed:
        mb.setupFixed(k, body.mass_kg, inertia, parent_link, to_bt_quat(R_CB_CP), to_bt(e_CP),
                      to_bt(d_CB));
        break;
      case BodyJoint::kRoot:
        break;
    }
  }
  mb.finalizeMultiDof();
  // Bullet's defaults damp and clamp every multibody; a UR arm has neither.
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(1.0e3);
  mb.setHasSelfCollision(false);
  mb.setUseGyroTerm(true);
  mb.setCanSleep(false);
}

}  // namespace

struct World::Impl {
  detail::UrdfTree tree;
  std::vector<Eigen::Isometry3d> T_body_com;  // per tree body: its Bullet (CoM, principal) frame
  // Arm links index arm.mb. The gripper's links index grip->mb: the same multibody in multibody
  // mode; in kinematic mode the gripper is a multibody of its own whose kinematic base (the
  // gripper body) we move with the flange, so contact rows span 8 instead of 14 coordinates.
  std::array<int, robot::kNumJoints> arm_links{};
  int wrist3_link = -1;   // in arm.mb
  int gripper_link = -1;  // in grip->mb; -1 is the base there
  bool has_gripper = false;
  std::array<int, 2> pad_links{{-1, -1}};
  int flange_link = -1;  // in grip->mb: carries the sensor and TCP frames
  Eigen::Isometry3d T_flange_sensor = Eigen::Isometry3d::Identity();  // flange_link's body frame
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_w3com_gripcom = Eigen::Isometry3d::Identity();  // split gripper base pose
  std::vector<int> wrench_links;  // bodies beyond the sensor: gripper body, pads
  double pad_upper_m = 0.0;
  double stroke_m = 0.0;  // pad face gap at q = 0

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<GraspDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btMultiBody>> multibodies;  // added to the world
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  // Kinematic arm: its colliders that payloads can touch, and whether the arm multibody is in
  // the Bullet world. Out of it, Bullet spends nothing on it (articulated-body pass, integration,
  // collider update); we pose its colliders. It is in whenever a payload is near one of them,
  // so every contact with it is solved with a multibody Bullet has just stepped.
  std::vector<btMultiBodyLinkCollider*> arm_colliders;
  bool arm_in_world = true;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::array<btMultiBodyJointMotor*, robot::kNumJoints> arm_motors{};
  std::array<btMultiBodyJointMotor*, 2> pad_motors{};
  std::unique_ptr<btMultiBodyJointFeedback> feedback;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  // payloads, id = index; each with its block frame relative to its CoM frame and its spec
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
    bool asleep = false;   // a static object until woken (see sleep_step)
  };
  double next_rest_snapshot_s = kRestWindow;
  std::vector<Payload> payloads;
  std::vector<const btCollisionObject*> gripper_objects;  // colliders of wrench_links
  const btCollisionObject* bar_object = nullptr;
  const btCollisionObject* table_object = nullptr;
  double pad_mean_radius_m = 0.0;  // rho_bar of the real (URDF) pad face
  int held_payload = -1;           // last physics step
  double creep_angle_rad = 0.0;    // total turned by the creep law

  // Sticking grasp held as a rigid attachment (WorldParams::grasp_stick_switching): the payload
  // is a static, non-responding object we move with the gripper base; its pad contacts keep
  // their points and impulses (the warm start when they resume).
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
  } stick;
  // the split gripper's base after place_split_gripper: CoM pose, velocity, angular velocity
  Eigen::Isometry3d grip_base_pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d grip_base_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d grip_base_omega = Eigen::Vector3d::Zero();

  MultiBodyView arm;
  MultiBodyView grip_own;
  MultiBodyView* grip = &arm;
  bool split = false;

  // gripper servo
  bool gripper_closing = false;
  double pad_setpoint_m = 0.0;
  double pad_setpoint_speed_m_per_s = 0.0;

  std::vector<BodyState> wrench_prev;  // wrench_links before the step
  std::vector<BodyState> wrench_now;
  BodyState flange_prev;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  // Takes everything out of the Bullet world before it goes, also when the World constructor
  // threw half-way (the World destructor does not run then).
  ~Impl() {
    if (!world) return;
    for (auto& p : payloads) world->removeRigidBody(p.body.get());
    for (auto& body : statics) world->removeRigidBody(body.get());
    for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    for (auto& body : multibodies) world->removeMultiBody(body.get());
  }

  void update_kinematics() {
    if (arm_in_world) arm.update();
    if (split) grip->update();
  }

  // Kinematic arm: out of the Bullet world unless a payload is within kArmWakeGap of one of its
  // colliders (called after the arm's pose for the step is set).
  void update_arm_membership() {
    bool near = false;
    const btVector3 grow(kArmWakeGap, kArmWakeGap, kArmWakeGap);
    for (const Payload& p : payloads) {
      btVector3 lo, hi;
      p.body->getCollisionShape()->getAabb(p.body->getWorldTransform(), lo, hi);
      lo -= grow;
      hi += grow;
      for (const btMultiBodyLinkCollider* c : arm_colliders) {
        btVector3 c_lo, c_hi;
        c->getCollisionShape()->getAabb(c->getWorldTransform(), c_lo, c_hi);
        near = near || TestAabbAgainstAabb2(lo, hi, c_lo, c_hi);
      }
    }
    if (near == arm_in_world) return;
    if (near) {
      world->addMultiBody(arm.mb);
    } else {
      world->removeMultiBody(arm.mb);
    }
    arm_in_world = near;
  }

  // Split kinematic gripper: its base follows wrist 3 (pose and velocity), from arm's kinematics.
  void place_split_gripper() {
    const BodyState w3 = arm.body_state(wrist3_link);
    Eigen::Isometry3d T_w3 = Eigen::Isometry3d::Identity();
    T_w3.linear() = w3.R_world_com;
    T_w3.translation() = w3.com_m;
    const Eigen::Isometry3d T_g = T_w3 * T_w3com_gripcom;
    btMultiBody& g = *grip->mb;
    grip_base_pose = T_g;
    grip_base_omega = w3.omega_rad_per_s;
    grip_base_v = w3.v_m_per_s + w3.omega_rad_per_s.cross(T_g.translation() - w3.com_m);
    g.setBaseWorldTransform(to_bt(T_g));
    g.setBaseOmega(to_bt(grip_base_omega));
    g.setBaseVel(to_bt(grip_base_v));
    if (stick.active) place_stuck_payload();
  }

  // The stuck payload where the gripper base carries it, moving with it.
  void place_stuck_payload() {
    btRigidBody& body = *stuck_body();
    const Eigen::Isometry3d T = grip_base_pose * stick.T_base_com;
    const btTransform T_bt = to_bt(T);
    body.setWorldTransform(T_bt);
    body.setInterpolationWorldTransform(T_bt);
    body.setCenterOfMassTransform(T_bt);
    body.setLinearVelocity(
        to_bt(grip_base_v + grip_base_omega.cross(T.translation() - grip_base_pose.translation())));
    body.setAngularVelocity(to_bt(grip_base_omega));
  }

  // the rigidly carried payload's body, or null
  btRigidBody* stuck_body() const {
    return stick.active ? payloads[static_cast<std::size_t>(stick.payload)].body.get() : nullptr;
  }

  // A payload as a static object (the solver and the integrator skip it), or dynamic again.
  static void make_static(btRigidBody& body) {
    body.setMassProps(0.0, btVector3(0.0, 0.0, 0.0));
    body.updateInertiaTensor();
  }
  static void make_dynamic(Payload& p) {
    p.body->setMassProps(p.spec.mass_kg, to_bt(p.inertia_diag_kg_m2));
    p.body->updateInertiaTensor();
  }

  BodyState payload_state(const btRigidBody& body) const {
    BodyState s;
    const Eigen::Isometry3d T = to_eigen(body.getWorldTransform());
    s.com_m = T.translation();
    s.R_world_com = T.linear();
    s.v_m_per_s = to_eigen(body.getLinearVelocity());
    s.omega_rad_per_s = to_eigen(body.getAngularVelocity());
    return s;
  }

  // The gap a carried payload keeps to everything but the pads while its grasp is held rigidly:
  // kStickGap plus the way its corners can go in kStickLookahead at its speed (other objects
  // near a carried payload are at rest: the table, the bar, blocks waiting).
  double stick_gap_m(const btRigidBody& body) const {
    btVector3 lo, hi;
    body.getCollisionShape()->getAabb(body.getWorldTransform(), lo, hi);
    const double reach = 0.5 * (hi - lo).length();
    const double speed =
        body.getLinearVelocity().length() + body.getAngularVelocity().length() * reach;
    return kStickGap + speed * kStickLookahead;
  }

  // Whether a collider other than `body` itself (and, unless movable_only, the gripper's), that
  // collides with payloads, has its bounding box within `gap_m` of the body's; movable_only:
  // static ones (table, bar, sleeping payloads) do not count, the stuck payload does.
  bool collider_near(const btRigidBody& body, bool movable_only, double gap_m) const {
    auto box_of = [](const btCollisionObject& object, btVector3& lo, btVector3& hi) {
      object.getCollisionShape()->getAabb(object.getWorldTransform(), lo, hi);
    };
    const btBroadphaseProxy* self = body.getBroadphaseHandle();
    btVector3 lo, hi;
    box_of(body, lo, hi);
    const btVector3 grow(gap_m, gap_m, gap_m);
    lo -= grow;
    hi += grow;
    const btCollisionObject* stuck = stuck_body();
    const btCollisionObjectArray& objects = world->getCollisionObjectArray();
    for (int i = 0; i < objects.size(); ++i) {
      const btCollisionObject* other = objects[i];
      if (other == &body) continue;
      if (movable_only && other->isStaticObject() && other != stuck) continue;
      if (!movable_only && std::find(gripper_objects.begin(), gripper_objects.end(), other) !=
                               gripper_objects.end()) {
        continue;
      }
      const btBroadphaseProxy* proxy = other->getBroadphaseHandle();
      if ((proxy->m_collisionFilterGroup & self->m_collisionFilterMask) == 0 ||
          (self->m_collisionFilterGroup & proxy->m_collisionFilterMask) == 0) {
        continue;
      }
      btVector3 other_lo, other_hi;
      box_of(*other, other_lo, other_hi);
      if (TestAabbAgainstAabb2(lo, hi, other_lo, other_hi)) return true;
    }
    return false;
  }

  // Rigid attachment of payload h: static (the solver skips it) and not responding (its pad
  // contacts are tracked, not solved).
  void stick_payload(int h) {
    btRigidBody& body = *payloads[static_cast<std::size_t>(h)].body;
    stick.active = true;
    stick.payload = h;
    const btMultiBody& g = *grip->mb;
    grip_base_pose = to_eigen(g.getBaseWorldTransform());
    stick.T_base_com = grip_base_pose.inverse() * to_eigen(body.getWorldTransform());
    for (std::size_t p = 0; p < 2; ++p) stick.pad_hold_m[p] = g.getJointPos(pad_links[p]);
    stick.prev = payload_state(body);
    stick.flags = body.getCollisionFlags();
    make_static(body);
    body.setCollisionFlags(body.getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    dispatcher->stuck = &body;
    dispatcher->pads = {gripper_objects[1], gripper_objects[2]};
  }

  // Back to a dynamic payload in its pad contacts, moving as it moved with the gripper.
  void release_stick() {
    if (!stick.active) return;
    Payload& p = payloads[static_cast<std::size_t>(stick.payload)];
    make_dynamic(p);
    p.body->setCollisionFlags(stick.flags);
    dispatcher->stuck = nullptr;
    stick.active = false;
    stick.settle_s = 0.0;
  }
};

World::World(const WorldParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  params_.validate();
  Impl& m = *impl_;
  detail::TreeOptions tree_options;
  tree_options.keep_fixed_joint = kSensorMountJoint;
  if (!params_.gripper_enabled) tree_options.drop_joint = kSensorMountJoint;
  m.tree = detail::load_urdf_tree(params_.urdf_path, tree_options);
  const auto& bodies = m.tree.bodies;
  const int n_bodies = static_cast<int>(bodies.size());
  const bool kinematic = params_.arm_mode == ArmMode::kKinematic;

  // Bullet frames: each body's CoM with principal axes.
  std::vector<Eigen::Vector3d> inertia_diag(bodies.size());
  m.T_body_com.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Eigen::Matrix3d R;
    principal_axes(bodies[i].inertia_com_body, R, inertia_diag[i]);
    m.T_body_com[i] = Eigen::Isometry3d::Identity();
    m.T_body_com[i].linear() = R;
    m.T_body_com[i].translation() = bodies[i].com_body_m;
    if (i > 0 && bodies[i].mass_kg <= 0.0) {
      throw std::invalid_argument("URDF body '" + bodies[i].name + "' beyond joint '" +
                                  bodies[i].joint_name + "' has no mass");
    }
  }

  // Where things are (tree body indices).
  std::array<int, robot::kNumJoints> arm_bodies{};
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    arm_bodies[j] = -1;
    for (std::size_t i = 1; i < bodies.size(); ++i) {
      if (bodies[i].joint_name == robot::kUr5eJointNames[j]) arm_bodies[j] = static_cast<int>(i);
    }
    if (arm_bodies[j] < 0 ||
        bodies[static_cast<std::size_t>(arm_bodies[j])].joint != BodyJoint::kRevolute) {
      throw std::invalid_argument("URDF: no revolute joint '" +
                                  std::string(robot::kUr5eJointNames[j]) + "'");
    }
  }
  const int wrist3_body = m.tree.body_of(kSensorLink);
  if (wrist3_body != arm_bodies[robot::kNumJoints - 1]) {
    throw std::invalid_argument("URDF: ft_sensor must be fixed to wrist_3_link");
  }
  int gripper_body = -1;
  std::array<int, 2> pad_bodies{{-1, -1}};
  if (params_.gripper_enabled) {
    gripper_body = m.tree.body_of(kGripperLink);
    if (gripper_body <= 0 || bodies[static_cast<std::size_t>(gripper_body)].name != kGripperLink ||
        bodies[static_cast<std::size_t>(gripper_body)].parent != wrist3_body) {
      throw std::invalid_argument(
          "URDF: gripper_base must follow wrist 3 through the fixed joint ft_sensor-gripper_base");
    }
    for (std::size_t p = 0; p < 2; ++p) {
      const int b = m.tree.body_of(kPadLinks[p]);
      if (b <= 0 || bodies[static_cast<std::size_t>(b)].joint != BodyJoint::kPrismatic ||
          bodies[static_cast<std::size_t>(b)].parent != gripper_body) {
        throw std::invalid_argument(std::string("URDF: pad '") + kPadLinks[p] +
                                    "' must be a prismatic child of gripper_base");
      }
      pad_bodies[p] = b;
    }
    // The gripper subtree must come last (depth-first order) to split it off.
    for (int b = gripper_body + 1; b < n_bodies; ++b) {
      if (bodies[static_cast<std::size_t>(b)].parent != gripper_body) {
        throw std::invalid_argument("URDF: only the two pads may hang on gripper_base");
      }
    }
  }
  m.split = kinematic && params_.gripper_enabled;
  const int arm_last_body = m.split ? gripper_body - 1 : n_bodies - 1;

  // Bullet world.
  // Pools sized for this scene (a dozen colliders); the defaults (4096 manifolds and
  // algorithms) cost a trial several megabytes of zeroed memory. Bullet allocates beyond them.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = 64;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = 64;
  m.collision_config = std::make_unique<btDefaultCollisionConfiguration>(pools);
  m.dispatcher = std::make_unique<GraspDispatcher>(m.collision_config.get());
  m.broadphase = std::make_unique<btDbvtBroadphase>();
  m.solver = std::make_unique<btMultiBodyConstraintSolver>();
  m.world = std::make_unique<btMultiBodyDynamicsWorld>(m.dispatcher.get(), m.broadphase.get(),
                                                       m.solver.get(), m.collision_config.get());
  m.world->setGravity(btVector3(0.0, 0.0, -params_.gravity_m_per_s2));
  btContactSolverInfo& info = m.world->getSolverInfo();
  info.m_numIterations = params_.solver_iterations;
  if (params_.articulated_warm_starting) info.m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
  // Bullet stops iterating when the largest squared impulse change of an iteration is below this
  info.m_leastSquaresResidualThreshold =
      params_.solver_tolerance_N_s * params_.solver_tolerance_N_s;

  // The arm multibody, world frame = UR base frame.
  const Eigen::Isometry3d T_world_root = m.tree.body_link_pose(kBaseLink).inverse();
  m.multibodies.push_back(std::make_unique<btMultiBody>(arm_last_body, bodies[0].mass_kg,
                                                        to_bt(inertia_diag[0]), true, false));
  btMultiBody& arm_mb = *m.multibodies.back();
  arm_mb.setBaseWorldTransform(to_bt(T_world_root * m.T_body_com[0]));
  setup_links(arm_mb, bodies, m.T_body_com, inertia_diag, 0, 1, arm_last_body);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) m.arm_links[j] = arm_bodies[j] - 1;
  m.wrist3_link = wrist3_body - 1;
  m.world->addMultiBody(&arm_mb);

  btMultiBody* grip_mb = &arm_mb;
  int grip_root = 0;
  if (m.split) {
    const Body& gripper = bodies[static_cast<std::size_t>(gripper_body)];
    m.multibodies.push_back(std::make_unique<btMultiBody>(
        n_bodies - 1 - gripper_body, gripper.mass_kg,
        to_bt(inertia_diag[static_cast<std::size_t>(gripper_body)]), false, false));
    grip_mb = m.multibodies.back().get();
    grip_root = gripper_body;
    setup_links(*grip_mb, bodies, m.T_body_com, inertia_diag, gripper_body, gripper_body + 1,
                n_bodies - 1);
    m.T_w3com_gripcom = m.T_body_com[static_cast<std::size_t>(wrist3_body)].inverse() *
                        gripper.T_parent_body0 *
                        m.T_body_com[static_cast<std::size_t>(gripper_body)];
    m.world->addMultiBody(grip_mb);
  }
  auto grip_link = [&](int body) { return body - grip_root - 1; };

  if (params_.gripper_enabled) {
    const Body& gripper = bodies[static_cast<std::size_t>(gripper_body)];
    const Body& wrist3 = bodies[static_cast<std::size_t>(wrist3_body)];
    m.has_gripper = true;
    m.gripper_link = grip_link(gripper_body);
    for (std::size_t p = 0; p < 2; ++p) m.pad_links[p] = grip_link(pad_bodies[p]);
    m.flange_link = m.gripper_link;
    m.T_flange_sensor = gripper.T_parent_body0.inverse() * wrist3.frames.at(kSensorLink);
    m.T_flange_tcp = gripper.frames.at(kTcpLink);
    m.wrench_links = {m.gripper_link, m.pad_links[0], m.pad_links[1]};
    const Body& left_pad = bodies[static_cast<std::size_t>(pad_bodies[0])];
    const Body& right_pad = bodies[static_cast<std::size_t>(pad_bodies[1])];
    m.pad_upper_m = left_pad.upper;
    // face gap when open: distance between pad centres minus one pad thickness (along closing)
    const double centre_gap =
        (left_pad.T_parent_body0.translation() - right_pad.T_parent_body0.translation()).norm();
    const Eigen::Vector3d half =
        left_pad.boxes.empty() ? Eigen::Vector3d::Zero() : left_pad.boxes[0].half_extents_m;
    m.stroke_m = centre_gap - 2.0 * half.dot(left_pad.axis_body.cwiseAbs());
    if (!m.split) {
      m.feedback = std::make_unique<btMultiBodyJointFeedback>();
      arm_mb.getLink(m.gripper_link).m_jointFeedback = m.feedback.get();
    }
  } else {
    // the bare arm: sensor and TCP frames on wrist 3 (the TCP where the gripper would put it)
    m.flange_link = m.wrist3_link;
    m.T_flange_sensor = m.tree.body_link_pose(kSensorLink);
    m.T_flange_tcp = m.T_flange_sensor * robot::gripper_flange_to_tcp();
  }
  m.wrench_prev.resize(m.wrench_links.size());
  m.wrench_now.resize(m.wrench_links.size());

  // Start pose from the analytic IK, nearest the usual elbow-up, tool-down configuration.
  Eigen::Isometry3d T_base_tcp = Eigen::Isometry3d::Identity();
  T_base_tcp.translation() = params_.start_tcp_position_base_m;
  const double angle = params_.start_tcp_rotvec_base_rad.norm();
  if (angle > 0.0) {
    T_base_tcp.linear() =
        Eigen::AngleAxisd(angle, params_.start_tcp_rotvec_base_rad / angle).toRotationMatrix();
  }
  robot::Vector6d seed;
  seed << -robot::kPi / 2.0, -robot::kPi / 2.0, robot::kPi / 2.0, -robot::kPi / 2.0,
      -robot::kPi / 2.0, 0.0;
  const auto q0 = robot::closest_solution(
      robot::inverse_kinematics(T_base_tcp, robot::gripper_flange_to_tcp(), seed[5]), seed);
  if (!q0) {
    const Eigen::Vector3d& p = params_.start_tcp_position_base_m;
    fields::reject(
        "scene.start_tcp_position_base_m",
        "[" + value_text(p.x()) + ", " + value_text(p.y()) + ", " + value_text(p.z()) + "]",
        "a start pose the arm reaches (controller.task.waypoints.start_m)");
  }
  q_setpoint_rad_ = *q0;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    arm_mb.setJointPos(m.arm_links[j], q_setpoint_rad_[static_cast<Eigen::Index>(j)]);
    arm_mb.setJointVel(m.arm_links[j], 0.0);
  }

  // Payload spec.
  const PayloadSpec& spec = params_.payload;
  const bool with_payload = spec.start != PayloadStart::kNone;
  double pad_start_m = 0.0;
  if (spec.start == PayloadStart::kInGripper) {
    // closing axis = the pad axis; the block's y side lies along it
    pad_start_m = std::max(0.0, 0.5 * (m.stroke_m - spec.size_m.y()) - kPadStartGap);
  }
  if (m.has_gripper) {
    for (std::size_t p = 0; p < 2; ++p) grip_mb->setJointPos(m.pad_links[p], pad_start_m);
  }
  m.pad_setpoint_m = pad_start_m;

  m.arm.attach(&arm_mb, 0, m.T_body_com);
  if (m.split) {
    m.grip_own.attach(grip_mb, grip_root, m.T_body_com);
    m.grip = &m.grip_own;
    m.place_split_gripper();
    m.grip->update();
  }
  for (auto& body : m.multibodies) {
    btMultiBody& mb = *body;
    mb.updateCollisionObjectWorldTransforms(m.arm.world_to_local, m.arm.local_origin);
  }
  m.arm.update();  // the call above reused the arm's scratch arrays

  // Colliders. Bullet treats a multibody link as kinematic (infinite mass, pose set by us) only
  // if it and all its ancestors, the base included, have a collider flagged kinematic.
  auto make_shape = [&](const Body& body,
                        const Eigen::Isometry3d& T_com_body) -> btCollisionShape* {
    if (body.boxes.empty()) {
      m.shapes.push_back(std::make_unique<btSphereShape>(1e-3));  // never collides (mask 0)
      return m.shapes.back().get();
    }
    const Eigen::Isometry3d T_com_box0 = T_com_body * body.boxes[0].T_body_box;
    if (body.boxes.size() == 1 && T_com_box0.isApprox(Eigen::Isometry3d::Identity(), 1e-12)) {
      m.shapes.push_back(std::make_unique<btBoxShape>(to_bt(body.boxes[0].half_extents_m)));
      return m.shapes.back().get();
    }
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& box : body.boxes) {
      m.shapes.push_back(std::make_unique<btBoxShape>(to_bt(box.half_extents_m)));
      compound->addChildShape(to_bt(T_com_body * box.T_body_box), m.shapes.back().get());
    }
    m.shapes.push_back(std::move(compound));
    return m.shapes.back().get();
  };
  // One collider per tree body b of multibody mb (link -1 = base).
  auto add_collider = [&](btMultiBody& mb, const MultiBodyView& view, int link, int b,
                          bool kinematic_body) {
    const bool is_pad = b == pad_bodies[0] || b == pad_bodies[1];
    Body body = bodies[static_cast<std::size_t>(b)];
    if (is_pad) {
      // shrink the contact face (the box sides across the closing axis), see pad_footprint_scale;
      // the real face (first box) gives the mean radius of the creep model
      std::vector<double> face;
      for (detail::BoxGeom& box : body.boxes) {
        for (Eigen::Index i = 0; i < 3; ++i) {
          const Eigen::Vector3d side_body = box.T_body_box.linear().col(i);
          if (std::abs(side_body.dot(body.axis_body)) < 0.5) {
            if (&box == &body.boxes.front()) face.push_back(2.0 * box.half_extents_m[i]);
            box.half_extents_m[i] *= params_.pad_footprint_scale;
          }
        }
      }
      if (face.size() == 2) m.pad_mean_radius_m = rectangle_mean_radius_m(face[0], face[1]);
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, link);
    collider->setCollisionShape(
        make_shape(body, m.T_body_com[static_cast<std::size_t>(b)].inverse()));
    collider->setWorldTransform(to_bt(view.world_com_pose(link)));
    collider->setActivationState(DISABLE_DEACTIVATION);
    if (is_pad) {
      collider->setFriction(params_.pad_friction);
      collider->setContactStiffnessAndDamping(params_.pad_contact_stiffness_N_per_m,
                                              params_.pad_contact_damping_N_s_per_m);
      collider->setCollisionFlags(collider->getCollisionFlags() |
                                  btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      m.world->addCollisionObject(collider.get(), kGroupPad, kGroupPayload | kGroupStatic);
    } else {
      collider->setFriction(params_.table_friction);
      int mask = kGroupPayload | kGroupStatic;
      if (kinematic_body) {
        collider->setCollisionFlags(collider->getCollisionFlags() |
                                    btCollisionObject::CF_KINEMATIC_OBJECT);
        mask = body.boxes.empty() ? 0 : kGroupPayload;  // a kinematic body cannot push the table
      }
      if (link < 0 && !kinematic_body) mask = 0;  // the fixed base sits on the table
      m.world->addCollisionObject(collider.get(), kGroupArm, mask);
      if (kinematic_body && &mb == m.arm.mb && (mask & kGroupPayload) != 0) {
        m.arm_colliders.push_back(collider.get());
      }
    }
    if (link < 0) {
      mb.setBaseCollider(collider.get());
    } else {
      mb.getLink(link).m_collider = collider.get();
    }
    m.colliders.push_back(std::move(collider));
  };
  if (kinematic) add_collider(arm_mb, m.arm, -1, 0, true);
  for (int b = 1; b <= arm_last_body; ++b) {
    const bool arm_body = std::find(arm_bodies.begin(), arm_bodies.end(), b) != arm_bodies.end();
    const bool kinematic_body = kinematic && arm_body;
    if (bodies[static_cast<std::size_t>(b)].boxes.empty() && !kinematic_body) continue;
    add_collider(arm_mb, m.arm, b - 1, b, kinematic_body);
  }
  if (m.split) {
    add_collider(*grip_mb, *m.grip, -1, gripper_body, true);
    for (int b = gripper_body + 1; b < n_bodies; ++b) {
      if (bodies[static_cast<std::size_t>(b)].boxes.empty()) continue;
      add_collider(*grip_mb, *m.grip, grip_link(b), b, false);
    }
  }
  for (int link : m.wrench_links) {
    m.gripper_objects.push_back(link < 0 ? grip_mb->getBaseCollider()
                                         : grip_mb->getLink(link).m_collider);
  }

  const double dt = params_.physics_dt_s;
  if (!kinematic) {
    // UR-like joint servo: motors with the UR5e torque limits.
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const int link = m.arm_links[j];
      const double effort = bodies[static_cast<std::size_t>(arm_bodies[j])].effort > 0.0
                                ? bodies[static_cast<std::size_t>(arm_bodies[j])].effort
                                : robot::kUr5eJointLimits.torque_max_Nm[j];
      auto motor = std::make_unique<btMultiBodyJointMotor>(&arm_mb, link, 0.0, effort * dt);
      motor->setPositionTarget(q_setpoint_rad_[static_cast<Eigen::Index>(j)],
                               params_.servo_position_gain);
      motor->setVelocityTarget(0.0, 1.0);
      m.arm_motors[j] = motor.get();
      m.world->addMultiBodyConstraint(motor.get());
      m.constraints.push_back(std::move(motor));
    }
  }
  if (m.has_gripper) {
    // Gripper: a force-limited motor per pad (each pad squeezes with at most grip_force_N), the
    // pads coupled by a gear (both joint axes point to the centre, so q_left = q_right).
    for (std::size_t p = 0; p < 2; ++p) {
      const int link = m.pad_links[p];
      auto motor =
          std::make_unique<btMultiBodyJointMotor>(grip_mb, link, 0.0, params_.grip_force_N * dt);
      motor->setPositionTarget(pad_start_m, 1.0);
      motor->setVelocityTarget(0.0, 1.0);
      m.pad_motors[p] = motor.get();
      m.world->addMultiBodyConstraint(motor.get());
      m.constraints.push_back(std::move(motor));
      const Body& pad = bodies[static_cast<std::size_t>(pad_bodies[p])];
      auto limit =
          std::make_unique<btMultiBodyJointLimitConstraint>(grip_mb, link, pad.lower, pad.upper);
      m.world->addMultiBodyConstraint(limit.get());
      m.constraints.push_back(std::move(limit));
    }
    auto gear = std::make_unique<btMultiBodyGearConstraint>(
        grip_mb, m.pad_links[0], grip_mb, m.pad_links[1], btVector3(0, 0, 0), btVector3(0, 0, 0),
        btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
    gear->setGearRatio(-1.0);
    gear->setErp(kGearErp);
    gear->setMaxAppliedImpulse(kGearMaxForce * dt);
    m.world->addMultiBodyConstraint(gear.get());
    m.constraints.push_back(std::move(gear));
  }

  // Table and bar: static boxes.
  auto add_static_box = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
    m.shapes.push_back(std::make_unique<btBoxShape>(to_bt(0.5 * size)));
    btRigidBody::btRigidBodyConstructionInfo ci(0.0, nullptr, m.shapes.back().get());
    ci.m_startWorldTransform.setIdentity();
    ci.m_startWorldTransform.setOrigin(to_bt(centre));
    ci.m_friction = params_.table_friction;
    auto body = std::make_unique<btRigidBody>(ci);
    m.world->addRigidBody(body.get(), kGroupStatic, kGroupArm | kGroupPad | kGroupPayload);
    m.statics.push_back(std::move(body));
    return static_cast<const btCollisionObject*>(m.statics.back().get());
  };
  m.table_object = add_static_box(
      Eigen::Vector3d(params_.table_center_xy_base_m.x(), params_.table_center_xy_base_m.y(),
                      params_.table_top_z_m - 0.5 * params_.table_thickness_m),
      Eigen::Vector3d(params_.table_size_xy_m.x(), params_.table_size_xy_m.y(),
                      params_.table_thickness_m));
  if (params_.bar_enabled) {
    const double h = params_.bar_top_z_m - params_.table_top_z_m;
    m.bar_object = add_static_box(
        Eigen::Vector3d(params_.bar_center_xy_base_m.x(), params_.bar_center_xy_base_m.y(),
                        params_.table_top_z_m + 0.5 * h),
        Eigen::Vector3d(params_.bar_width_m, params_.bar_length_m, h));
  }

  if (with_payload) {
    add_payload(spec);
    if (spec.start == PayloadStart::kInGripper) set_gripper(true);
  }

  for (std::size_t i = 0; i < m.wrench_links.size(); ++i) {
    m.wrench_prev[i] = m.grip->body_state(m.wrench_links[i]);
  }
  m.flange_prev = m.grip->body_state(m.flange_link);
  // At rest the accelerometer reads +g along the axis pointing up.
  specific_force_sensor_ =
      sensor_pose_base().linear().transpose() * Eigen::Vector3d(0.0, 0.0, params_.gravity_m_per_s2);
}

World::~World() = default;

void World::set_speedl(const Vector6d& twist_base, double accel_m_per_s2) {
  if (!twist_base.allFinite() || !std::isfinite(accel_m_per_s2) || accel_m_per_s2 <= 0.0) {
    twist_target_base_.setZero();  // a bad command stops the arm, like a protective stop
    return;
  }
  twist_target_base_ = twist_base;
  accel_m_per_s2_ = accel_m_per_s2;
}

void World::set_gripper(bool close) {
  Impl& m = *impl_;
  if (!m.has_gripper || close == m.gripper_closing) return;
  m.release_stick();
  m.gripper_closing = close;
  // Restart from where the pads are, so an opening gripper lets go at once.
  const btMultiBody& g = *m.grip->mb;
  m.pad_setpoint_m = 0.5 * (g.getJointPos(m.pad_links[0]) + g.getJointPos(m.pad_links[1]));
}

void World::set_gripper(bool close, double grip_force_N) {
  Impl& m = *impl_;
  if (m.has_gripper && std::isfinite(grip_force_N)) {
    const double force = std::clamp(grip_force_N, 10.0, 125.0);
    if (force != params_.grip_force_N) m.release_stick();
    params_.grip_force_N = force;
    for (btMultiBodyJointMotor* motor : m.pad_motors) {
      motor->setMaxAppliedImpulse(params_.grip_force_N * params_.physics_dt_s);
    }
  }
  set_gripper(close);
}

void World::servo_step(double dt_s) {
  Impl& m = *impl_;
  // speedl: ramp the commanded twist at the requested acceleration (linear and angular parts).
  Vector6d delta = twist_target_base_ - twist_cmd_base_;
  const double max_step = accel_m_per_s2_ * dt_s;
  for (Eigen::Index part = 0; part < 2; ++part) {
    auto seg = delta.segment<3>(3 * part);
    const double n = seg.norm();
    if (n > max_step) seg *= max_step / n;
  }
  twist_cmd_base_ += delta;

  // Joint speeds by damped least squares on the TCP Jacobian at the setpoint, then the joint
  // acceleration and speed limits, scaled uniformly so the direction of motion is kept.
  const robot::Matrix6d J =
      robot::geometric_jacobian(q_setpoint_rad_, robot::gripper_flange_to_tcp());
  Vector6d qd = robot::damped_least_squares(J, twist_cmd_base_, params_.dls_damping);
  Vector6d dqd = qd - qd_setpoint_rad_per_s_;
  const double accel_scale = dqd.cwiseAbs().maxCoeff() / (params_.joint_accel_max_rad_s2 * dt_s);
  if (accel_scale > 1.0) dqd /= accel_scale;
  qd = qd_setpoint_rad_per_s_ + dqd;
  const double speed_scale = qd.cwiseAbs().maxCoeff() / params_.joint_speed_max_rad_s;
  if (speed_scale > 1.0) qd /= speed_scale;

  btMultiBody& arm_mb = *m.arm.mb;
  if (params_.arm_mode == ArmMode::kMultibody) {
    // The motors aim at the setpoint at the start of the step plus its speed over the step, so
    // the joint lands on the integrated setpoint at the end of it.
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      m.arm_motors[j]->setPositionTarget(q_setpoint_rad_[i], params_.servo_position_gain);
      m.arm_motors[j]->setVelocityTarget(qd[i], 1.0);
    }
  }
  q_setpoint_rad_ += qd * dt_s;
  qd_setpoint_rad_per_s_ = qd;
  if (params_.arm_mode == ArmMode::kKinematic) {
    // Kinematic links are not integrated by Bullet: put them at the end of the step, moving at
    // the step's speed, so the dynamic bodies they carry see that speed in the solve.
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      arm_mb.setJointPos(m.arm_links[j], q_setpoint_rad_[i]);
      arm_mb.setJointVel(m.arm_links[j], qd[i]);
    }
    m.arm.update();
    if (!m.arm_in_world) {
      arm_mb.updateCollisionObjectWorldTransforms(m.arm.world_to_local, m.arm.local_origin);
    }
    if (m.split) m.place_split_gripper();
    m.update_arm_membership();
  }

  if (!m.has_gripper) return;
  // Gripper: the pad setpoint travels at the finger speed; when the pads are blocked the motors
  // saturate at the grip force.
  const double target = m.gripper_closing ? m.pad_upper_m : 0.0;
  const double step = std::clamp(target - m.pad_setpoint_m, -params_.finger_speed_m_per_s * dt_s,
                                 params_.finger_speed_m_per_s * dt_s);
  m.pad_setpoint_speed_m_per_s = step / dt_s;
  for (std::size_t p = 0; p < 2; ++p) {
    if (m.stick.active) {  // blocked by the payload: the pads stay where they stopped
      m.pad_motors[p]->setPositionTarget(m.stick.pad_hold_m[p], 1.0);
      m.pad_motors[p]->setVelocityTarget(0.0, 1.0);
    } else {
      m.pad_motors[p]->setPositionTarget(m.pad_setpoint_m, 1.0);
      m.pad_motors[p]->setVelocityTarget(m.pad_setpoint_speed_m_per_s, 1.0);
    }
  }
  m.pad_setpoint_m += step;
}

void World::step_physics() {
  Impl& m = *impl_;
  const double dt = params_.physics_dt_s;
  servo_step(dt);
  m.world->stepSimulation(dt, 0, dt);
  m.update_kinematics();
  update_wrench(dt);
  grasp_creep_step(dt);
  sleep_step(dt);
  time_s_ += dt;
}

void World::step_control() {
  const int steps = static_cast<int>(std::lround(params_.control_period_s / params_.physics_dt_s));
  // A 500 Hz sensor sample: the mean over the period's physics steps (wrench_sensor_mean_ and
  // specific_force_sensor_ hold the last step's values until the end of the loop).
  Vector6d wrench_sum = Vector6d::Zero();
  Eigen::Vector3d specific_force_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < steps; ++i) {
    step_physics();
    wrench_sum += wrench_sensor_mean_;
    specific_force_sum += specific_force_sensor_;
  }
  wrench_sensor_mean_ = wrench_sum / static_cast<double>(steps);
  specific_force_sensor_ = specific_force_sum / static_cast<double>(steps);
  Impl& m = *impl_;
  if (time_s() >= m.next_rest_snapshot_s) {
    for (auto& p : m.payloads) {
      p.rest_snapshot_older = p.rest_snapshot_newer;
      p.rest_snapshot_newer = to_eigen(p.body->getWorldTransform());
      ++p.rest_snapshots;
    }
    m.next_rest_snapshot_s += kRestWindow;
  }
}

void World::update_wrench(double dt_s) {
  Impl& m = *impl_;
  const MultiBodyView& view = *m.grip;
  const Eigen::Vector3d g(0.0, 0.0, -params_.gravity_m_per_s2);
  const Eigen::Isometry3d T_com_sensor =
      m.T_body_com[static_cast<std::size_t>(view.tree_body(m.flange_link))].inverse() *
      m.T_flange_sensor;

  // Specific force of the sensor origin (a material point of the flange).
  const BodyState f0 = m.flange_prev;
  const BodyState f1 = view.body_state(m.flange_link);
  const Eigen::Vector3d lever0 = f0.R_world_com * T_com_sensor.translation();
  const Eigen::Vector3d lever1 = f1.R_world_com * T_com_sensor.translation();
  const Eigen::Vector3d v0 = f0.v_m_per_s + f0.omega_rad_per_s.cross(lever0);
  const Eigen::Vector3d v1 = f1.v_m_per_s + f1.omega_rad_per_s.cross(lever1);
  const Eigen::Matrix3d R_world_sensor1 = f1.R_world_com * T_com_sensor.linear();
  specific_force_sensor_ = R_world_sensor1.transpose() * ((v1 - v0) / dt_s - g);
  m.flange_prev = f1;
  if (m.wrench_links.empty()) return;

  // Lever arms about the sensor origin where the forces acted: the start of the step.
  const Eigen::Vector3d origin = f0.com_m + lever0;
  // Force and torque (about origin) the robot exerts on the gripper = rate of momentum change
  // of the gripper bodies minus gravity minus the contact forces on them.
  Eigen::Vector3d f_on_gripper = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau_on_gripper = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.wrench_links.size(); ++i) {
    const int link = m.wrench_links[i];
    m.wrench_now[i] = view.body_state(link);
    const BodyState& before = m.wrench_prev[i];
    const BodyState& now = m.wrench_now[i];
    const NetLoad load = net_load(before, now, view.mass(link), view.inertia(link), g, dt_s);
    f_on_gripper += load.force_N;
    tau_on_gripper += load.torque_com_Nm + (before.com_m - origin).cross(load.force_N);
  }
  pad_normal_force_N_ = {0.0, 0.0};
  const btCollisionObject* stuck = nullptr;
  if (m.stick.active) {
    // The stuck payload moves with the gripper: the pads' force on it is its rate of momentum
    // change minus its weight (its pad contacts are not solved); it pushes back on the gripper.
    const Impl::Payload& p = m.payloads[static_cast<std::size_t>(m.stick.payload)];
    stuck = p.body.get();
    const BodyState& before = m.stick.prev;
    const BodyState now = m.payload_state(*p.body);
    const NetLoad load = net_load(before, now, p.spec.mass_kg, p.inertia_diag_kg_m2, g, dt_s);
    const Eigen::Vector3d& f = load.force_N;
    f_on_gripper += f;  // the payload's wrench on the gripper is -(f, tau)
    tau_on_gripper += load.torque_com_Nm + (before.com_m - origin).cross(f);
    m.stick.force_N = f;
    m.stick.torque_com_Nm = load.torque_com_Nm;
    m.stick.com_m = before.com_m;
    m.stick.prev = now;
    // the pads squeeze with the grip force each, plus half the load along the closing axis
    const Eigen::Vector3d axis = (m.grip->world_com_pose(m.pad_links[1]).translation() -
                                  m.grip->world_com_pose(m.pad_links[0]).translation())
                                     .normalized();
    const double along = f.dot(axis);
    pad_normal_force_N_ = {params_.grip_force_N + 0.5 * along, params_.grip_force_N - 0.5 * along};
  }
  const int manifolds = m.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* manifold = m.dispatcher->getManifoldByIndexInternal(k);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    if (stuck && (a == stuck || b == stuck)) continue;  // tracked, not solved
    const bool on_a =
        std::find(m.gripper_objects.begin(), m.gripper_objects.end(), a) != m.gripper_objects.end();
    const bool on_b =
        std::find(m.gripper_objects.begin(), m.gripper_objects.end(), b) != m.gripper_objects.end();
    if (on_a == on_b) continue;  // not touching the gripper, or internal to it
    const btCollisionObject* mine = on_a ? a : b;
    const int pad = mine == m.gripper_objects[1] ? 0 : (mine == m.gripper_objects[2] ? 1 : -1);
    for (int j = 0; j < manifold->getNumContacts(); ++j) {
      const btManifoldPoint& pt = manifold->getContactPoint(j);
      if (pad >= 0)
        pad_normal_force_N_[static_cast<std::size_t>(pad)] += pt.m_appliedImpulse / dt_s;
      // Impulse on body A; body B receives the opposite. Bullet applies each side at its own
      // surface point, and with soft pads these differ by the penetration, so the pair's
      // tangential force leaves a spurious moment (pA - pB) x f_t of a few mN m at 100 N grip.
      // The lever arm is taken at the object's point: a soft pad deforms, the contact lies on
      // the object's surface, and the static reading then equals weight and r x f exactly.
      const btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      const Eigen::Vector3d f = to_eigen(impulse) * ((on_a ? 1.0 : -1.0) / dt_s);
      const Eigen::Vector3d p =
          to_eigen(on_a ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
      f_on_gripper -= f;
      tau_on_gripper -= (p - origin).cross(f);
    }
  }
  m.wrench_prev.swap(m.wrench_now);
  // On the robot: the opposite, in sensor axes.
  const Eigen::Matrix3d R_world_sensor0 = f0.R_world_com * T_com_sensor.linear();
  wrench_sensor_mean_.head<3>() = -(R_world_sensor0.transpose() * f_on_gripper);
  wrench_sensor_mean_.tail<3>() = -(R_world_sensor0.transpose() * tau_on_gripper);
}

Vector6d World::q_rad() const {
  Vector6d q;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    q[static_cast<Eigen::Index>(j)] = impl_->arm.mb->getJointPos(impl_->arm_links[j]);
  }
  return q;
}

Vector6d World::qd_rad_per_s() const {
  Vector6d qd;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    qd[static_cast<Eigen::Index>(j)] = impl_->arm.mb->getJointVel(impl_->arm_links[j]);
  }
  return qd;
}

Eigen::Isometry3d World::tcp_pose_base() const {
  return impl_->grip->world_body_pose(impl_->flange_link) * impl_->T_flange_tcp;
}

Eigen::Isometry3d World::sensor_pose_base() const {
  return impl_->grip->world_body_pose(impl_->flange_link) * impl_->T_flange_sensor;
}

Vector6d World::tcp_twist_base() const {
  const BodyState s = impl_->grip->body_state(impl_->flange_link);
  const Eigen::Vector3d p_tcp = tcp_pose_base().translation();
  Vector6d twist;
  twist.head<3>() = s.v_m_per_s + s.omega_rad_per_s.cross(p_tcp - s.com_m);
  twist.tail<3>() = s.omega_rad_per_s;
  return twist;
}

Vector6d World::joint_feedback_wrench_sensor() const {
  const Impl& m = *impl_;
  if (!m.feedback) return Vector6d::Zero();
  // Bullet: the spatial force across the sensor-mount joint in the gripper's CoM frame (top =
  // force, bottom = moment about the CoM), robot on gripper; on the robot it is the opposite.
  const Eigen::Vector3d f_com = to_eigen(m.feedback->m_reactionForces.m_topVec);
  const Eigen::Vector3d tau_com = to_eigen(m.feedback->m_reactionForces.m_bottomVec);
  const Eigen::Isometry3d T_com_sensor =
      m.T_body_com[static_cast<std::size_t>(m.grip->tree_body(m.gripper_link))].inverse() *
      m.T_flange_sensor;
  // moment about the sensor origin, CoM axes
  const Eigen::Vector3d tau_sensor_com = tau_com + (-T_com_sensor.translation()).cross(f_com);
  Vector6d w;
  w.head<3>() = -(T_com_sensor.linear().transpose() * f_com);
  w.tail<3>() = -(T_com_sensor.linear().transpose() * tau_sensor_com);
  return w;
}

GripperState World::gripper_state() const {
  const Impl& m = *impl_;
  GripperState s;
  if (!m.has_gripper) return s;
  const btMultiBody& g = *m.grip->mb;
  const double q0 = g.getJointPos(m.pad_links[0]);
  const double q1 = g.getJointPos(m.pad_links[1]);
  const double speed =
      std::max(std::abs(g.getJointVel(m.pad_links[0])), std::abs(g.getJointVel(m.pad_links[1])));
  s.width_m = m.stroke_m - q0 - q1;
  s.closing = m.gripper_closing;
  const double q = 0.5 * (q0 + q1);
  // Like a Robotiq status: stopped on an object (short of fully closed, setpoint ahead), or in
  // motion while the setpoint travels or a pad still moves.
  s.object_detected = m.gripper_closing && speed <= kPadMovingSpeed &&
                      q < m.pad_upper_m - kPadClosedMargin &&
                      m.pad_setpoint_m > q + kPadClosedMargin;
  s.moving = !s.object_detected && (speed > kPadMovingSpeed || m.pad_setpoint_speed_m_per_s != 0.0);
  return s;
}

bool World::has_payload() const {
  return !impl_->payloads.empty();
}

int World::payload_count() const {
  return static_cast<int>(impl_->payloads.size());
}

Eigen::Vector3d resting_block_centre_base(const WorldParams& params, const PayloadSpec& spec) {
  // On the bar if its footprint (long side along base x) overlaps it, else on the table.
  const Eigen::Vector3d half = 0.5 * spec.size_m;
  const Eigen::Vector3d& p = spec.table_position_base_m;
  const bool on_bar =
      params.bar_enabled &&
      std::abs(p.x() - params.bar_center_xy_base_m.x()) < half.x() + 0.5 * params.bar_width_m &&
      std::abs(p.y() - params.bar_center_xy_base_m.y()) < half.y() + 0.5 * params.bar_length_m;
  return {p.x(), p.y(), (on_bar ? params.bar_top_z_m : params.table_top_z_m) + half.z()};
}

int World::add_payload(const PayloadSpec& spec_in) {
  Impl& m = *impl_;
  PayloadSpec spec = spec_in;
  {
    WorldParams check = params_;
    check.payload = spec;
    check.validate();  // names the bad payload field
  }
  if (spec.start == PayloadStart::kNone) spec.start = PayloadStart::kOnTable;
  if (spec.start == PayloadStart::kInGripper && (!m.has_gripper || !m.payloads.empty())) {
    throw std::invalid_argument(
        "PayloadSpec.start: kInGripper only for the first payload, with the gripper");
  }
  // Payload: a uniform box of mass (1 - a) m plus a point mass a m at c / a, so the CoM is at c;
  // a is the smallest fraction that keeps the point within 90 % of the half extents.
  const Eigen::Vector3d c = spec.com_offset_block_m;
  const Eigen::Vector3d half = 0.5 * spec.size_m;
  double a = 0.0;
  for (int i = 0; i < 3; ++i) a = std::max(a, std::abs(c[i]) / (0.9 * half[i]));
  a = std::min(a, 1.0);
  const double m_total = spec.mass_kg;
  Eigen::Matrix3d I_com =
      box_inertia((1.0 - a) * m_total, spec.size_m) + point_inertia((1.0 - a) * m_total, -c);
  if (a > 0.0) I_com += point_inertia(a * m_total, c / a - c);
  Eigen::Matrix3d R;
  Eigen::Vector3d diag;
  principal_axes(I_com, R, diag);
  Impl::Payload payload;
  payload.spec = spec;
  payload.inertia_diag_kg_m2 = diag;
  payload.T_block_com.linear() = R;
  payload.T_block_com.translation() = c;

  auto compound = std::make_unique<btCompoundShape>();
  m.shapes.push_back(std::make_unique<btBoxShape>(to_bt(half)));
  compound->addChildShape(to_bt(payload.T_block_com.inverse()), m.shapes.back().get());
  btCollisionShape* shape = compound.get();
  m.shapes.push_back(std::move(compound));

  Eigen::Isometry3d T_world_block = Eigen::Isometry3d::Identity();
  if (spec.start == PayloadStart::kOnTable) {
    T_world_block.translation() = resting_block_centre_base(params_, spec);
  } else {
    // block z up, block x along tool x, grasp point at the TCP
    const Eigen::Isometry3d T_world_tcp = m.grip->world_body_pose(m.flange_link) * m.T_flange_tcp;
    T_world_block = T_world_tcp * Eigen::AngleAxisd(robot::kPi, Eigen::Vector3d::UnitX()) *
                    Eigen::Translation3d(-spec.grasp_point_m, 0.0, 0.0);
  }
  btRigidBody::btRigidBodyConstructionInfo ci(m_total, nullptr, shape, to_bt(diag));
  ci.m_startWorldTransform = to_bt(T_world_block * payload.T_block_com);
  ci.m_friction = 1.0;  // Bullet multiplies frictions: pad and table coefficients apply as set
  ci.m_linearDamping = 0.0;
  ci.m_angularDamping = 0.0;
  payload.body = std::make_unique<btRigidBody>(ci);
  payload.body->setActivationState(DISABLE_DEACTIVATION);
  m.world->addRigidBody(payload.body.get(), kGroupPayload,
                        kGroupArm | kGroupPad | kGroupStatic | kGroupPayload);
  m.payloads.push_back(std::move(payload));
  return static_cast<int>(m.payloads.size()) - 1;
}

PayloadTruth World::payload_truth() const {
  return payload_truth(0);
}

PayloadTruth World::payload_truth(int id) const {
  const Impl& m = *impl_;
  PayloadTruth t;
  if (id < 0 || id >= static_cast<int>(m.payloads.size())) return t;
  const Impl::Payload& p = m.payloads[static_cast<std::size_t>(id)];
  const Eigen::Isometry3d T_world_com = to_eigen(p.body->getWorldTransform());
  t.T_base_block = T_world_com * p.T_block_com.inverse();
  Eigen::Isometry3d T_world_pads = m.grip->world_body_pose(m.flange_link);
  if (m.has_gripper) {
    T_world_pads.translation() = 0.5 * (m.grip->world_com_pose(m.pad_links[0]).translation() +
                                        m.grip->world_com_pose(m.pad_links[1]).translation());
  }
  t.T_pads_block = T_world_pads.inverse() * t.T_base_block;
  t.com_base_m = T_world_com.translation();
  t.velocity_base_m_per_s = to_eigen(p.body->getLinearVelocity());
  t.mass_kg = p.spec.mass_kg;
  t.com_offset_block_m = p.T_block_com.translation();
  const Eigen::Matrix3d R_block_com = p.T_block_com.linear();
  t.inertia_com_block_kg_m2 =
      R_block_com * p.inertia_diag_kg_m2.asDiagonal() * R_block_com.transpose();
  return t;
}

double World::creep_angle_rad() const {
  return impl_->creep_angle_rad;
}

bool World::grasp_rigid() const {
  return impl_->stick.active;
}

bool World::payload_asleep(int id) const {
  const Impl& m = *impl_;
  return id >= 0 && id < static_cast<int>(m.payloads.size()) &&
         m.payloads[static_cast<std::size_t>(id)].asleep;
}

int World::held_payload() const {
  return impl_->held_payload;
}

namespace {
// Whether the manifold has a point closer than the margin (touching).
bool touching(const btPersistentManifold& manifold) {
  for (int j = 0; j < manifold.getNumContacts(); ++j) {
    if (manifold.getContactPoint(j).getDistance() < kTouchDistance) return true;
  }
  return false;
}
}  // namespace

bool World::resting_on_support(int id, double tolerance_deg) const {
  const Impl& m = *impl_;
  const int n = static_cast<int>(m.payloads.size());
  if (id < 0 || id >= n || !m.bar_object) return false;
  // supported[i]: i rests on the bar, directly or through a stack; filled from the bar up
  std::vector<char> supported(static_cast<std::size_t>(n), 0);
  auto at_rest = [&](int i) {
    const Impl::Payload& p = m.payloads[static_cast<std::size_t>(i)];
    const btRigidBody& b = *p.body;
    const Eigen::Matrix3d R =
        to_eigen(b.getWorldTransform()).linear() * p.T_block_com.linear().transpose();
    const double tilt_deg = std::acos(std::clamp(R(2, 2), -1.0, 1.0)) * 180.0 / robot::kPi;
    if (tilt_deg >= tolerance_deg) return false;
    if (p.rest_snapshots < 2) {
      return b.getLinearVelocity().length() < kRestSpeed &&
             b.getAngularVelocity().length() < kRestAngularSpeed;
    }
    const Eigen::Isometry3d moved =
        p.rest_snapshot_older.inverse() * to_eigen(b.getWorldTransform());
    return moved.translation().norm() < kRestDisplacement &&
           Eigen::AngleAxisd(moved.rotation()).angle() < kRestRotation;
  };
  auto toucher = [&](const btPersistentManifold& mf, const btCollisionObject* self) {
    return mf.getBody0() == self ? mf.getBody1() : mf.getBody0();
  };
  // contacts of each payload: bar, table, gripper, other payloads (and which one lies below)
  std::vector<char> on_bar(static_cast<std::size_t>(n), 0), on_table_or_gripper = on_bar;
  std::vector<std::vector<int>> below(static_cast<std::size_t>(n));
  const int manifolds = m.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* mf = m.dispatcher->getManifoldByIndexInternal(k);
    if (!touching(*mf)) continue;
    for (int i = 0; i < n; ++i) {
      const btCollisionObject* self = m.payloads[static_cast<std::size_t>(i)].body.get();
      if (mf->getBody0() != self && mf->getBody1() != self) continue;
      const btCollisionObject* other = toucher(*mf, self);
      const std::size_t si = static_cast<std::size_t>(i);
      if (other == m.bar_object) {
        on_bar[si] = 1;
      } else if (other == m.table_object ||
                 std::find(m.gripper_objects.begin(), m.gripper_objects.end(), other) !=
                     m.gripper_objects.end()) {
        on_table_or_gripper[si] = 1;
      } else {
        for (int o = 0; o < n; ++o) {
          if (m.payloads[static_cast<std::size_t>(o)].body.get() == other &&
              m.payloads[static_cast<std::size_t>(o)].body->getWorldTransform().getOrigin().z() <
                  self->getWorldTransform().getOrigin().z()) {
            below[si].push_back(o);
          }
        }
      }
    }
  }
  // a payload counts if at rest, level, clear of table and gripper, and on the bar or on a
  // counted payload (iterate to a fixed point: n passes settle any stack)
  for (int pass = 0; pass < n; ++pass) {
    for (int i = 0; i < n; ++i) {
      const std::size_t si = static_cast<std::size_t>(i);
      if (supported[si] || on_table_or_gripper[si] || !at_rest(i)) continue;
      bool ok = on_bar[si] != 0;
      for (int o : below[si]) ok = ok || supported[static_cast<std::size_t>(o)] != 0;
      supported[si] = ok ? 1 : 0;
    }
  }
  return supported[static_cast<std::size_t>(id)] != 0;
}

void World::grasp_creep_step(double dt_s) {
  Impl& m = *impl_;
  m.held_payload = -1;
  if (!m.has_gripper || m.payloads.empty()) return;
  const Eigen::Vector3d pad_c[2] = {m.grip->world_com_pose(m.pad_links[0]).translation(),
                                    m.grip->world_com_pose(m.pad_links[1]).translation()};
  Eigen::Vector3d axis = pad_c[1] - pad_c[0];
  if (axis.norm() < 1e-9) return;
  axis.normalize();  // closing axis, left to right
  const Eigen::Vector3d centre = 0.5 * (pad_c[0] + pad_c[1]);
  // Load ratio of the grasp (the two pads' elliptic limit surface of the real pad,
  // grasp_friction.hpp), from the summed loads, so how the solver shares them between the pads
  // does not matter: lambda = sqrt((f / (mu N))^2 + (tau / (mu N rho_bar))^2), N = N_1 + N_2;
  // -1 without a capacity.
  const double mu = params_.pad_friction;
  const double rho = m.pad_mean_radius_m;
  const double lambda0 = params_.creep_onset_load_ratio;
  auto load_ratio = [&](double n_sum, const Eigen::Vector3d& f, double tau) {
    const double cap = mu * n_sum;
    if (cap <= 0.0 || rho <= 0.0) return -1.0;
    const double g_tau = tau / (cap * rho);
    return std::sqrt(g_tau * g_tau + (f / cap).squaredNorm());
  };
  if (m.stick.active) {
    // Rigidly carried: the pads' load from the payload's motion, the normal force the motors'
    // squeeze. Below the creep onset the creep law is still, so nothing turns; above it, or with
    // anything near, the contacts take over again.
    m.held_payload = m.stick.payload;
    const Eigen::Vector3d F = m.stick.force_N;
    const double tau = (m.stick.torque_com_Nm + (m.stick.com_m - centre).cross(F)).dot(axis);
    const double lambda = load_ratio(2.0 * params_.grip_force_N, F - F.dot(axis) * axis, tau);
    const btRigidBody& body = *m.stuck_body();
    if (lambda < 0.0 || lambda > lambda0 || m.collider_near(body, false, m.stick_gap_m(body))) {
      m.release_stick();
    }
    return;
  }
  // Loads each pad puts on each payload: normal force, tangential force, torque about the
  // closing axis through the pads' midpoint; a payload touching both pads is held.
  const std::size_t n = m.payloads.size();
  struct Load {
    double N = 0.0;
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    double tau = 0.0;
  };
  std::vector<std::array<Load, 2>> loads(n);
  const int manifolds = m.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* mf = m.dispatcher->getManifoldByIndexInternal(k);
    const btCollisionObject* a = mf->getBody0();
    const btCollisionObject* b = mf->getBody1();
    int pad = -1;
    bool pad_is_a = false;
    for (int p = 0; p < 2; ++p) {
      const btCollisionObject* obj = m.gripper_objects[static_cast<std::size_t>(p) + 1];
      if (obj == a || obj == b) {
        pad = p;
        pad_is_a = obj == a;
      }
    }
    if (pad < 0) continue;
    const btCollisionObject* other = pad_is_a ? b : a;
    for (std::size_t i = 0; i < n; ++i) {
      if (m.payloads[i].body.get() != other) continue;
      Load& load = loads[i][static_cast<std::size_t>(pad)];
      for (int j = 0; j < mf->getNumContacts(); ++j) {
        const btManifoldPoint& pt = mf->getContactPoint(j);
        const btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                  pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                  pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
        // force on the payload (impulse is on body A)
        const Eigen::Vector3d f = to_eigen(impulse) * ((pad_is_a ? -1.0 : 1.0) / dt_s);
        const Eigen::Vector3d x =
            to_eigen(pad_is_a ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
        const double fn = f.dot(axis);
        load.N += std::abs(fn);
        load.f += f - fn * axis;
        load.tau += (x - centre).cross(f).dot(axis);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (loads[i][0].N > kHeldNormalForce && loads[i][1].N > kHeldNormalForce) {
      m.held_payload = static_cast<int>(i);
      break;
    }
  }
  if (m.held_payload < 0) {
    m.stick.settle_s = 0.0;
    return;
  }
  const std::size_t h = static_cast<std::size_t>(m.held_payload);
  const double n_sum = loads[h][0].N + loads[h][1].N;
  const double cap = mu * n_sum;
  const double lambda =
      load_ratio(n_sum, loads[h][0].f + loads[h][1].f, loads[h][0].tau + loads[h][1].tau);
  if (lambda < 0.0) return;
  if (params_.grasp_stick_switching && m.split) {
    // A grasp that sticks with margin, settled: carried rigidly from here (Impl::Stick).
    const btMultiBody& g = *m.grip->mb;
    const btRigidBody& body = *m.payloads[h].body;
    const Eigen::Vector3d c = to_eigen(body.getCenterOfMassPosition());
    const Eigen::Vector3d v_rigid =
        m.grip_base_v + m.grip_base_omega.cross(c - m.grip_base_pose.translation());
    const bool settled =
        m.gripper_closing && std::abs(g.getJointVel(m.pad_links[0])) < kPadMovingSpeed &&
        std::abs(g.getJointVel(m.pad_links[1])) < kPadMovingSpeed &&
        lambda < kStickEnterShare * lambda0 &&
        (to_eigen(body.getLinearVelocity()) - v_rigid).norm() < kSleepSpeed &&
        (to_eigen(body.getAngularVelocity()) - m.grip_base_omega).norm() < kSleepAngularSpeed &&
        !m.collider_near(body, false, m.stick_gap_m(body));
    m.stick.settle_s = settled ? m.stick.settle_s + dt_s : 0.0;
    if (m.stick.settle_s >= kStickSettleTime) {
      m.stick_payload(m.held_payload);
      return;
    }
  }
  if (params_.creep_rate_gain_rad_per_s <= 0.0 || lambda <= lambda0) return;
  const Eigen::Vector3d g_f = (loads[h][0].f + loads[h][1].f) / cap;
  const double g_tau = (loads[h][0].tau + loads[h][1].tau) / (cap * rho);
  const double rate = std::min(
      params_.creep_max_rate_rad_per_s,
      params_.creep_rate_gain_rad_per_s * (lambda - lambda0) / std::max(kCreepEps, 1.0 - lambda));
  // Direction: normal to the limit surface, against the friction the pads exert (the payload
  // gives way to its load), scaled so a pure torque turns at `rate` and a pure force slides at
  // rate * rho_bar.
  const double g_norm = lambda;
  const double angle = -rate * dt_s * g_tau / g_norm;
  const Eigen::Vector3d shift = -rate * dt_s * rho * g_f / g_norm;
  // Move the payload relative to the pads (quasi-static: its velocity stays the pads'), about
  // the closing axis through the pads' midpoint, and move the pad-payload contact anchors on the
  // payload back by the creep (the contact slid: the anchor stays with the pad).
  btRigidBody& body = *m.payloads[h].body;
  const Eigen::Isometry3d T_old = to_eigen(body.getWorldTransform());
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  D.translation() = centre - D.linear() * centre + shift;
  const Eigen::Isometry3d T_new = D * T_old;
  const btTransform T_bt = to_bt(T_new);
  body.setWorldTransform(T_bt);
  body.setCenterOfMassTransform(T_bt);
  // anchor point on the payload: the material point L keeps its world place T_old L (its drift
  // from the pad's anchor, which Bullet's anchor correction works off, is kept)
  const btTransform T_shift = T_bt.inverse() * to_bt(T_old);
  for (int k = 0; k < manifolds; ++k) {
    btPersistentManifold* mf = m.dispatcher->getManifoldByIndexInternal(k);
    const bool payload_a = mf->getBody0() == &body;
    if (!payload_a && mf->getBody1() != &body) continue;
    const btCollisionObject* other = payload_a ? mf->getBody1() : mf->getBody0();
    if (other != m.gripper_objects[1] && other != m.gripper_objects[2]) continue;
    for (int j = 0; j < mf->getNumContacts(); ++j) {
      btManifoldPoint& pt = mf->getContactPoint(j);
      if (payload_a) {
        pt.m_localPointA = T_shift * pt.m_localPointA;
      } else {
        pt.m_localPointB = T_shift * pt.m_localPointB;
      }
    }
  }
  m.creep_angle_rad += std::abs(angle);
}

void World::sleep_step(double dt_s) {
  Impl& m = *impl_;
  if (!params_.sleep_resting_payloads) return;
  for (Impl::Payload& p : m.payloads) {
    btRigidBody& body = *p.body;
    if (&body == m.stuck_body()) {
      p.still_s = 0.0;
      continue;
    }
    const bool near = m.collider_near(body, true, kWakeDistance);
    if (p.asleep) {
      if (!near) continue;
      // wake: dynamic again, at rest; its contacts kept their points and impulses
      Impl::make_dynamic(p);
      body.forceActivationState(DISABLE_DEACTIVATION);
      p.asleep = false;
      p.still_s = 0.0;
      continue;
    }
    const bool still = body.getLinearVelocity().length() < kSleepSpeed &&
                       body.getAngularVelocity().length() < kSleepAngularSpeed;
    p.still_s = still && !near ? p.still_s + dt_s : 0.0;
    if (p.still_s == 0.0) p.moved = true;
    if (p.still_s < (p.moved ? kSleepTime : kSpawnSleepTime)) continue;
    // sleep: only gravity and its supports act on it, so it would stay where it is; as a static
    // object the solver and the integrator skip it (its contacts with the supports are kept, so
    // resting_on_support still sees them)
    body.setLinearVelocity(btVector3(0.0, 0.0, 0.0));
    body.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
    Impl::make_static(body);
    body.forceActivationState(ISLAND_SLEEPING);
    p.asleep = true;
  }
}

std::vector<MassPoint> World::gripper_mass_points() const {
  const Impl& m = *impl_;
  std::vector<MassPoint> out;
  for (int link : m.wrench_links) {
    out.push_back({m.grip->mass(link), m.grip->world_com_pose(link).translation()});
  }
  return out;
}

}  // namespace wabench::harness
