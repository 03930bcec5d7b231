// Building the world: URDF -> Bullet bodies, shapes, joints and motors, the table and bar, and
// payload spawn (world_build.hpp).
#include "world_build.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controller/number_text.hpp"
#include "harness/analysis/grasp_friction.hpp"
#include "servo.hpp"

namespace wabench::harness {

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

namespace detail {
namespace {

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

// Pads start this far from the block when the payload starts in the gripper [m].
constexpr double kPadStartGap = 5e-4;
// The gear constraint's impulse bound is generous; its drift correction is gentle.
constexpr double kGearMaxForce = 1.0e4;
constexpr double kGearErp = 0.1;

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

// The arm joints' bodies (revolute, named like the UR5e's joints) and wrist 3 carrying the sensor.
void find_arm_bodies(const UrdfTree& tree, BuildPlan& plan) {
  const auto& bodies = tree.bodies;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    plan.arm_bodies[j] = -1;
    for (std::size_t i = 1; i < bodies.size(); ++i) {
      if (bodies[i].joint_name == robot::kUr5eJointNames[j])
        plan.arm_bodies[j] = static_cast<int>(i);
    }
    if (plan.arm_bodies[j] < 0 ||
        bodies[static_cast<std::size_t>(plan.arm_bodies[j])].joint != BodyJoint::kRevolute) {
      throw std::invalid_argument("URDF: no revolute joint '" +
                                  std::string(robot::kUr5eJointNames[j]) + "'");
    }
  }
  plan.wrist3_body = tree.body_of(kSensorLink);
  if (plan.wrist3_body != plan.arm_bodies[robot::kNumJoints - 1]) {
    throw std::invalid_argument("URDF: ft_sensor must be fixed to wrist_3_link");
  }
}

// The gripper body on wrist 3 and its two prismatic pads, last in the tree.
void find_gripper_bodies(const UrdfTree& tree, BuildPlan& plan) {
  const auto& bodies = tree.bodies;
  const int gripper_body = tree.body_of(kGripperLink);
  plan.gripper_body = gripper_body;
  if (gripper_body <= 0 || bodies[static_cast<std::size_t>(gripper_body)].name != kGripperLink ||
      bodies[static_cast<std::size_t>(gripper_body)].parent != plan.wrist3_body) {
    throw std::invalid_argument(
        "URDF: gripper_base must follow wrist 3 through the fixed joint ft_sensor-gripper_base");
  }
  for (std::size_t p = 0; p < 2; ++p) {
    const int b = tree.body_of(kPadLinks[p]);
    if (b <= 0 || bodies[static_cast<std::size_t>(b)].joint != BodyJoint::kPrismatic ||
        bodies[static_cast<std::size_t>(b)].parent != gripper_body) {
      throw std::invalid_argument(std::string("URDF: pad '") + kPadLinks[p] +
                                  "' must be a prismatic child of gripper_base");
    }
    plan.pad_bodies[p] = b;
  }
  // The gripper subtree must come last (depth-first order) to split it off.
  for (int b = gripper_body + 1; b < plan.n_bodies; ++b) {
    if (bodies[static_cast<std::size_t>(b)].parent != gripper_body) {
      throw std::invalid_argument("URDF: only the two pads may hang on gripper_base");
    }
  }
}

btCollisionShape* make_shape(WorldState& m, const Body& body, const Eigen::Isometry3d& T_com_body) {
  if (body.boxes.empty()) {
    m.bullet.shapes.push_back(std::make_unique<btSphereShape>(1e-3));  // never collides (mask 0)
    return m.bullet.shapes.back().get();
  }
  const Eigen::Isometry3d T_com_box0 = T_com_body * body.boxes[0].T_body_box;
  if (body.boxes.size() == 1 && T_com_box0.isApprox(Eigen::Isometry3d::Identity(), 1e-12)) {
    m.bullet.shapes.push_back(std::make_unique<btBoxShape>(to_bt(body.boxes[0].half_extents_m)));
    return m.bullet.shapes.back().get();
  }
  auto compound = std::make_unique<btCompoundShape>();
  for (const auto& box : body.boxes) {
    m.bullet.shapes.push_back(std::make_unique<btBoxShape>(to_bt(box.half_extents_m)));
    compound->addChildShape(to_bt(T_com_body * box.T_body_box), m.bullet.shapes.back().get());
  }
  m.bullet.shapes.push_back(std::move(compound));
  return m.bullet.shapes.back().get();
}

// A pad's contact face shrunk (the box sides across the closing axis), see pad_footprint_scale;
// the real face (first box) gives the mean radius of the creep model.
void shrink_pad_face(WorldState& m, Body& body, const WorldParams& params) {
  std::vector<double> face;
  for (BoxGeom& box : body.boxes) {
    for (Eigen::Index i = 0; i < 3; ++i) {
      const Eigen::Vector3d side_body = box.T_body_box.linear().col(i);
      if (std::abs(side_body.dot(body.axis_body)) < 0.5) {
        if (&box == &body.boxes.front()) face.push_back(2.0 * box.half_extents_m[i]);
        box.half_extents_m[i] *= params.pad_footprint_scale;
      }
    }
  }
  if (face.size() == 2) m.links.pad_mean_radius_m = rectangle_mean_radius_m(face[0], face[1]);
}

// One collider for tree body b of multibody mb (link -1 = base). Bullet treats a multibody link
// as kinematic (infinite mass, pose set by us) only if it and all its ancestors, the base
// included, have a collider flagged kinematic.
void add_collider(WorldState& m, const BuildPlan& plan, const WorldParams& params, btMultiBody& mb,
                  const MultiBodyView& view, int link, int b, bool kinematic_body) {
  const bool is_pad = b == plan.pad_bodies[0] || b == plan.pad_bodies[1];
  Body body = m.links.tree.bodies[static_cast<std::size_t>(b)];
  if (is_pad) shrink_pad_face(m, body, params);
  auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, link);
  collider->setCollisionShape(
      make_shape(m, body, m.links.T_body_com[static_cast<std::size_t>(b)].inverse()));
  collider->setWorldTransform(to_bt(view.world_com_pose(link)));
  collider->setActivationState(DISABLE_DEACTIVATION);
  if (is_pad) {
    collider->setFriction(params.pad_friction);
    collider->setContactStiffnessAndDamping(params.pad_contact_stiffness_N_per_m,
                                            params.pad_contact_damping_N_s_per_m);
    collider->setCollisionFlags(collider->getCollisionFlags() |
                                btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    m.bullet.world->addCollisionObject(collider.get(), kGroupPad, kGroupPayload | kGroupStatic);
  } else {
    collider->setFriction(params.table_friction);
    int mask = kGroupPayload | kGroupStatic;
    if (kinematic_body) {
      collider->setCollisionFlags(collider->getCollisionFlags() |
                                  btCollisionObject::CF_KINEMATIC_OBJECT);
      mask = body.boxes.empty() ? 0 : kGroupPayload;  // a kinematic body cannot push the table
    }
    if (link < 0 && !kinematic_body) mask = 0;  // the fixed base sits on the table
    m.bullet.world->addCollisionObject(collider.get(), kGroupArm, mask);
    if (kinematic_body && &mb == m.bodies.arm.mb && (mask & kGroupPayload) != 0) {
      m.bodies.arm_colliders.push_back(collider.get());
    }
  }
  if (link < 0) {
    mb.setBaseCollider(collider.get());
  } else {
    mb.getLink(link).m_collider = collider.get();
  }
  m.bullet.colliders.push_back(std::move(collider));
}

const btCollisionObject* add_static_box(WorldState& m, const WorldParams& params,
                                        const Eigen::Vector3d& centre,
                                        const Eigen::Vector3d& size) {
  m.bullet.shapes.push_back(std::make_unique<btBoxShape>(to_bt(0.5 * size)));
  btRigidBody::btRigidBodyConstructionInfo ci(0.0, nullptr, m.bullet.shapes.back().get());
  ci.m_startWorldTransform.setIdentity();
  ci.m_startWorldTransform.setOrigin(to_bt(centre));
  ci.m_friction = params.table_friction;
  auto body = std::make_unique<btRigidBody>(ci);
  m.bullet.world->addRigidBody(body.get(), kGroupStatic, kGroupArm | kGroupPad | kGroupPayload);
  m.bullet.statics.push_back(std::move(body));
  return static_cast<const btCollisionObject*>(m.bullet.statics.back().get());
}

}  // namespace

BuildPlan load_bodies(WorldState& m, const WorldParams& params) {
  TreeOptions tree_options;
  tree_options.keep_fixed_joint = kSensorMountJoint;
  if (!params.gripper_enabled) tree_options.drop_joint = kSensorMountJoint;
  m.links.tree = load_urdf_tree(params.urdf_path, tree_options);
  const auto& bodies = m.links.tree.bodies;
  BuildPlan plan;
  plan.n_bodies = static_cast<int>(bodies.size());
  plan.kinematic = params.arm_mode == ArmMode::kKinematic;

  // Bullet frames: each body's CoM with principal axes.
  plan.inertia_diag.resize(bodies.size());
  m.links.T_body_com.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Eigen::Matrix3d R;
    principal_axes(bodies[i].inertia_com_body, R, plan.inertia_diag[i]);
    m.links.T_body_com[i] = Eigen::Isometry3d::Identity();
    m.links.T_body_com[i].linear() = R;
    m.links.T_body_com[i].translation() = bodies[i].com_body_m;
    if (i > 0 && bodies[i].mass_kg <= 0.0) {
      throw std::invalid_argument("URDF body '" + bodies[i].name + "' beyond joint '" +
                                  bodies[i].joint_name + "' has no mass");
    }
  }

  // Where things are (tree body indices).
  find_arm_bodies(m.links.tree, plan);
  if (params.gripper_enabled) find_gripper_bodies(m.links.tree, plan);
  m.bodies.split = plan.kinematic && params.gripper_enabled;
  plan.arm_last_body = m.bodies.split ? plan.gripper_body - 1 : plan.n_bodies - 1;
  return plan;
}

void create_bullet_world(WorldState& m, const WorldParams& params) {
  // Pools sized for this scene (a dozen colliders); the defaults (4096 manifolds and
  // algorithms) cost a trial several megabytes of zeroed memory. Bullet allocates beyond them.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = 64;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = 64;
  m.bullet.collision_config = std::make_unique<btDefaultCollisionConfiguration>(pools);
  m.bullet.dispatcher = std::make_unique<GraspDispatcher>(m.bullet.collision_config.get());
  m.bullet.broadphase = std::make_unique<btDbvtBroadphase>();
  m.bullet.solver = std::make_unique<btMultiBodyConstraintSolver>();
  m.bullet.world = std::make_unique<btMultiBodyDynamicsWorld>(
      m.bullet.dispatcher.get(), m.bullet.broadphase.get(), m.bullet.solver.get(),
      m.bullet.collision_config.get());
  m.bullet.world->setGravity(btVector3(0.0, 0.0, -params.gravity_m_per_s2));
  btContactSolverInfo& info = m.bullet.world->getSolverInfo();
  info.m_numIterations = params.solver_iterations;
  if (params.articulated_warm_starting) info.m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
  // Bullet stops iterating when the largest squared impulse change of an iteration is below this
  info.m_leastSquaresResidualThreshold = params.solver_tolerance_N_s * params.solver_tolerance_N_s;
}

void add_arm(WorldState& m, BuildPlan& plan) {
  const auto& bodies = m.links.tree.bodies;
  const Eigen::Isometry3d T_world_root = m.links.tree.body_link_pose(kBaseLink).inverse();
  m.bullet.multibodies.push_back(std::make_unique<btMultiBody>(
      plan.arm_last_body, bodies[0].mass_kg, to_bt(plan.inertia_diag[0]), true, false));
  btMultiBody& arm_mb = *m.bullet.multibodies.back();
  arm_mb.setBaseWorldTransform(to_bt(T_world_root * m.links.T_body_com[0]));
  setup_links(arm_mb, bodies, m.links.T_body_com, plan.inertia_diag, 0, 1, plan.arm_last_body);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) m.links.arm_links[j] = plan.arm_bodies[j] - 1;
  m.links.wrist3_link = plan.wrist3_body - 1;
  m.bullet.world->addMultiBody(&arm_mb);
  plan.arm_mb = &arm_mb;
  plan.grip_mb = &arm_mb;
  plan.grip_root = 0;
}

void add_split_gripper(WorldState& m, BuildPlan& plan) {
  if (!m.bodies.split) return;
  const auto& bodies = m.links.tree.bodies;
  const int gripper_body = plan.gripper_body;
  const Body& gripper = bodies[static_cast<std::size_t>(gripper_body)];
  m.bullet.multibodies.push_back(std::make_unique<btMultiBody>(
      plan.n_bodies - 1 - gripper_body, gripper.mass_kg,
      to_bt(plan.inertia_diag[static_cast<std::size_t>(gripper_body)]), false, false));
  plan.grip_mb = m.bullet.multibodies.back().get();
  plan.grip_root = gripper_body;
  setup_links(*plan.grip_mb, bodies, m.links.T_body_com, plan.inertia_diag, gripper_body,
              gripper_body + 1, plan.n_bodies - 1);
  m.links.T_w3com_gripcom =
      m.links.T_body_com[static_cast<std::size_t>(plan.wrist3_body)].inverse() *
      gripper.T_parent_body0 * m.links.T_body_com[static_cast<std::size_t>(gripper_body)];
  m.bullet.world->addMultiBody(plan.grip_mb);
}

void locate_tool_frames(WorldState& m, const BuildPlan& plan, const WorldParams& params) {
  const auto& bodies = m.links.tree.bodies;
  if (params.gripper_enabled) {
    const Body& gripper = bodies[static_cast<std::size_t>(plan.gripper_body)];
    const Body& wrist3 = bodies[static_cast<std::size_t>(plan.wrist3_body)];
    m.links.has_gripper = true;
    m.links.gripper_link = plan.grip_link(plan.gripper_body);
    for (std::size_t p = 0; p < 2; ++p) m.links.pad_links[p] = plan.grip_link(plan.pad_bodies[p]);
    m.links.flange_link = m.links.gripper_link;
    m.links.T_flange_sensor = gripper.T_parent_body0.inverse() * wrist3.frames.at(kSensorLink);
    m.links.T_flange_tcp = gripper.frames.at(kTcpLink);
    m.links.wrench_links = {m.links.gripper_link, m.links.pad_links[0], m.links.pad_links[1]};
    const Body& left_pad = bodies[static_cast<std::size_t>(plan.pad_bodies[0])];
    const Body& right_pad = bodies[static_cast<std::size_t>(plan.pad_bodies[1])];
    m.links.pad_upper_m = left_pad.upper;
    // face gap when open: distance between pad centres minus one pad thickness (along closing)
    const double centre_gap =
        (left_pad.T_parent_body0.translation() - right_pad.T_parent_body0.translation()).norm();
    const Eigen::Vector3d half =
        left_pad.boxes.empty() ? Eigen::Vector3d::Zero() : left_pad.boxes[0].half_extents_m;
    m.links.stroke_m = centre_gap - 2.0 * half.dot(left_pad.axis_body.cwiseAbs());
    if (!m.bodies.split) {
      m.bullet.feedback = std::make_unique<btMultiBodyJointFeedback>();
      plan.arm_mb->getLink(m.links.gripper_link).m_jointFeedback = m.bullet.feedback.get();
    }
  } else {
    // the bare arm: sensor and TCP frames on wrist 3 (the TCP where the gripper would put it)
    m.links.flange_link = m.links.wrist3_link;
    m.links.T_flange_sensor = m.links.tree.body_link_pose(kSensorLink);
    m.links.T_flange_tcp = m.links.T_flange_sensor * robot::gripper_flange_to_tcp();
  }
  m.wrench_prev.resize(m.links.wrench_links.size());
  m.wrench_now.resize(m.links.wrench_links.size());
}

void set_start_pose(WorldState& m, const BuildPlan& plan, const WorldParams& params) {
  // Start pose from the analytic IK, nearest the usual elbow-up, tool-down configuration.
  Eigen::Isometry3d T_base_tcp = Eigen::Isometry3d::Identity();
  T_base_tcp.translation() = params.start_tcp_position_base_m;
  const double angle = params.start_tcp_rotvec_base_rad.norm();
  if (angle > 0.0) {
    T_base_tcp.linear() =
        Eigen::AngleAxisd(angle, params.start_tcp_rotvec_base_rad / angle).toRotationMatrix();
  }
  robot::Vector6d seed;
  seed << -robot::kPi / 2.0, -robot::kPi / 2.0, robot::kPi / 2.0, -robot::kPi / 2.0,
      -robot::kPi / 2.0, 0.0;
  const auto q0 = robot::closest_solution(
      robot::inverse_kinematics(T_base_tcp, robot::gripper_flange_to_tcp(), seed[5]), seed);
  if (!q0) {
    const Eigen::Vector3d& p = params.start_tcp_position_base_m;
    fields::reject("scene.start_tcp_position_base_m",
                   "[" + controller::number_text(p.x()) + ", " + controller::number_text(p.y()) +
                       ", " + controller::number_text(p.z()) + "]",
                   "a start pose the arm reaches (controller.task.waypoints.start_m)");
  }
  m.servo.q_setpoint_rad = *q0;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    plan.arm_mb->setJointPos(m.links.arm_links[j],
                             m.servo.q_setpoint_rad[static_cast<Eigen::Index>(j)]);
    plan.arm_mb->setJointVel(m.links.arm_links[j], 0.0);
  }
}

void set_pad_start(WorldState& m, BuildPlan& plan, const WorldParams& params) {
  const PayloadSpec& spec = params.payload;
  double pad_start_m = 0.0;
  if (spec.start == PayloadStart::kInGripper) {
    // closing axis = the pad axis; the block's y side lies along it
    pad_start_m = std::max(0.0, 0.5 * (m.links.stroke_m - spec.size_m.y()) - kPadStartGap);
  }
  if (m.links.has_gripper) {
    for (std::size_t p = 0; p < 2; ++p)
      plan.grip_mb->setJointPos(m.links.pad_links[p], pad_start_m);
  }
  m.gripper.pad_setpoint_m = pad_start_m;
  plan.pad_start_m = pad_start_m;
}

void attach_views(WorldState& m, const BuildPlan& plan) {
  m.bodies.arm.attach(plan.arm_mb, 0, m.links.T_body_com);
  if (m.bodies.split) {
    m.bodies.grip_own.attach(plan.grip_mb, plan.grip_root, m.links.T_body_com);
    m.bodies.grip = &m.bodies.grip_own;
    place_split_gripper(m);
    m.bodies.grip->update();
  }
  for (auto& body : m.bullet.multibodies) {
    btMultiBody& mb = *body;
    mb.updateCollisionObjectWorldTransforms(m.bodies.arm.world_to_local, m.bodies.arm.local_origin);
  }
  m.bodies.arm.update();  // the call above reused the arm's scratch arrays
}

void add_colliders(WorldState& m, const BuildPlan& plan, const WorldParams& params) {
  const auto& bodies = m.links.tree.bodies;
  btMultiBody& arm_mb = *plan.arm_mb;
  if (plan.kinematic) add_collider(m, plan, params, arm_mb, m.bodies.arm, -1, 0, true);
  for (int b = 1; b <= plan.arm_last_body; ++b) {
    const bool arm_body =
        std::find(plan.arm_bodies.begin(), plan.arm_bodies.end(), b) != plan.arm_bodies.end();
    const bool kinematic_body = plan.kinematic && arm_body;
    if (bodies[static_cast<std::size_t>(b)].boxes.empty() && !kinematic_body) continue;
    add_collider(m, plan, params, arm_mb, m.bodies.arm, b - 1, b, kinematic_body);
  }
  if (m.bodies.split) {
    add_collider(m, plan, params, *plan.grip_mb, *m.bodies.grip, -1, plan.gripper_body, true);
    for (int b = plan.gripper_body + 1; b < plan.n_bodies; ++b) {
      if (bodies[static_cast<std::size_t>(b)].boxes.empty()) continue;
      add_collider(m, plan, params, *plan.grip_mb, *m.bodies.grip, plan.grip_link(b), b, false);
    }
  }
  for (int link : m.links.wrench_links) {
    m.links.gripper_objects.push_back(link < 0 ? plan.grip_mb->getBaseCollider()
                                               : plan.grip_mb->getLink(link).m_collider);
  }
}

void add_arm_motors(WorldState& m, const BuildPlan& plan, const WorldParams& params) {
  if (plan.kinematic) return;
  const auto& bodies = m.links.tree.bodies;
  const double dt = params.physics_dt_s;
  // UR-like joint servo: motors with the UR5e torque limits.
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    const int link = m.links.arm_links[j];
    const double effort = bodies[static_cast<std::size_t>(plan.arm_bodies[j])].effort > 0.0
                              ? bodies[static_cast<std::size_t>(plan.arm_bodies[j])].effort
                              : robot::kUr5eJointLimits.torque_max_Nm[j];
    auto motor = std::make_unique<btMultiBodyJointMotor>(plan.arm_mb, link, 0.0, effort * dt);
    motor->setPositionTarget(m.servo.q_setpoint_rad[static_cast<Eigen::Index>(j)],
                             params.servo_position_gain);
    motor->setVelocityTarget(0.0, 1.0);
    m.bodies.arm_motors[j] = motor.get();
    m.bullet.world->addMultiBodyConstraint(motor.get());
    m.bullet.constraints.push_back(std::move(motor));
  }
}

void add_gripper_motors(WorldState& m, const BuildPlan& plan, const WorldParams& params) {
  if (!m.links.has_gripper) return;
  const double dt = params.physics_dt_s;
  btMultiBody* grip_mb = plan.grip_mb;
  // Gripper: a force-limited motor per pad (each pad squeezes with at most grip_force_N), the
  // pads coupled by a gear (both joint axes point to the centre, so q_left = q_right).
  for (std::size_t p = 0; p < 2; ++p) {
    const int link = m.links.pad_links[p];
    auto motor =
        std::make_unique<btMultiBodyJointMotor>(grip_mb, link, 0.0, params.grip_force_N * dt);
    motor->setPositionTarget(plan.pad_start_m, 1.0);
    motor->setVelocityTarget(0.0, 1.0);
    m.bodies.pad_motors[p] = motor.get();
    m.bullet.world->addMultiBodyConstraint(motor.get());
    m.bullet.constraints.push_back(std::move(motor));
    const Body& pad = m.links.tree.bodies[static_cast<std::size_t>(plan.pad_bodies[p])];
    auto limit =
        std::make_unique<btMultiBodyJointLimitConstraint>(grip_mb, link, pad.lower, pad.upper);
    m.bullet.world->addMultiBodyConstraint(limit.get());
    m.bullet.constraints.push_back(std::move(limit));
  }
  auto gear = std::make_unique<btMultiBodyGearConstraint>(
      grip_mb, m.links.pad_links[0], grip_mb, m.links.pad_links[1], btVector3(0, 0, 0),
      btVector3(0, 0, 0), btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
  gear->setGearRatio(-1.0);
  gear->setErp(kGearErp);
  gear->setMaxAppliedImpulse(kGearMaxForce * dt);
  m.bullet.world->addMultiBodyConstraint(gear.get());
  m.bullet.constraints.push_back(std::move(gear));
}

void add_statics(WorldState& m, const WorldParams& params) {
  m.bullet.table_object = add_static_box(
      m, params,
      Eigen::Vector3d(params.table_center_xy_base_m.x(), params.table_center_xy_base_m.y(),
                      params.table_top_z_m - 0.5 * params.table_thickness_m),
      Eigen::Vector3d(params.table_size_xy_m.x(), params.table_size_xy_m.y(),
                      params.table_thickness_m));
  if (params.bar_enabled) {
    const double h = params.bar_top_z_m - params.table_top_z_m;
    m.bullet.bar_object = add_static_box(
        m, params,
        Eigen::Vector3d(params.bar_center_xy_base_m.x(), params.bar_center_xy_base_m.y(),
                        params.table_top_z_m + 0.5 * h),
        Eigen::Vector3d(params.bar_width_m, params.bar_length_m, h));
  }
}

void init_sensor(WorldState& m, const WorldParams& params) {
  for (std::size_t i = 0; i < m.links.wrench_links.size(); ++i) {
    m.wrench_prev[i] = m.bodies.grip->body_state(m.links.wrench_links[i]);
  }
  m.flange_prev = m.bodies.grip->body_state(m.links.flange_link);
  // At rest the accelerometer reads +g along the axis pointing up.
  m.sensor.specific_force_sensor = m.sensor_pose_base().linear().transpose() *
                                   Eigen::Vector3d(0.0, 0.0, params.gravity_m_per_s2);
}

int spawn_payload(WorldState& m, const WorldParams& params, const PayloadSpec& spec_in) {
  PayloadSpec spec = spec_in;
  {
    WorldParams check = params;
    check.payload = spec;
    check.validate();  // names the bad payload field
  }
  if (spec.start == PayloadStart::kNone) spec.start = PayloadStart::kOnTable;
  if (spec.start == PayloadStart::kInGripper && (!m.links.has_gripper || !m.payloads.empty())) {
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
  Payload payload;
  payload.spec = spec;
  payload.inertia_diag_kg_m2 = diag;
  payload.T_block_com.linear() = R;
  payload.T_block_com.translation() = c;

  auto compound = std::make_unique<btCompoundShape>();
  m.bullet.shapes.push_back(std::make_unique<btBoxShape>(to_bt(half)));
  compound->addChildShape(to_bt(payload.T_block_com.inverse()), m.bullet.shapes.back().get());
  btCollisionShape* shape = compound.get();
  m.bullet.shapes.push_back(std::move(compound));

  Eigen::Isometry3d T_world_block = Eigen::Isometry3d::Identity();
  if (spec.start == PayloadStart::kOnTable) {
    T_world_block.translation() = resting_block_centre_base(params, spec);
  } else {
    // block z up, block x along tool x, grasp point at the TCP
    const Eigen::Isometry3d T_world_tcp = m.tcp_pose_base();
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
  m.bullet.world->addRigidBody(payload.body.get(), kGroupPayload,
                               kGroupArm | kGroupPad | kGroupStatic | kGroupPayload);
  m.payloads.push_back(std::move(payload));
  return static_cast<int>(m.payloads.size()) - 1;
}

}  // namespace detail
}  // namespace wabench::harness
