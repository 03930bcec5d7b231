// Rigid carriage of a sticking grasp (rigid_grasp.hpp).
#include "rigid_grasp.hpp"

#include <cmath>

namespace wabench::harness::detail {
namespace {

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

// The gap a carried payload keeps to everything but the pads while its grasp is held rigidly:
// kStickGap plus the way its corners can go in kStickLookahead at its speed (other objects
// near a carried payload are at rest: the table, the bar, blocks waiting).
double stick_gap_m(const btRigidBody& body) {
  btVector3 lo, hi;
  body.getCollisionShape()->getAabb(body.getWorldTransform(), lo, hi);
  const double reach = 0.5 * (hi - lo).length();
  const double speed =
      body.getLinearVelocity().length() + body.getAngularVelocity().length() * reach;
  return kStickGap + speed * kStickLookahead;
}

// Rigid attachment of payload h: static (the solver skips it) and not responding (its pad
// contacts are tracked, not solved).
void stick_payload(WorldState& m, int h) {
  btRigidBody& body = *m.payloads[static_cast<std::size_t>(h)].body;
  Stick& stick = m.contact.stick;
  stick.active = true;
  stick.payload = h;
  const btMultiBody& g = *m.bodies.grip->mb;
  m.bodies.grip_base_pose = to_eigen(g.getBaseWorldTransform());
  stick.T_base_com = m.bodies.grip_base_pose.inverse() * to_eigen(body.getWorldTransform());
  for (std::size_t p = 0; p < 2; ++p) stick.pad_hold_m[p] = g.getJointPos(m.links.pad_links[p]);
  stick.prev = rigid_body_state(body);
  stick.flags = body.getCollisionFlags();
  make_static(body);
  body.setCollisionFlags(body.getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
  m.bullet.dispatcher->stuck = &body;
  m.bullet.dispatcher->pads = {m.links.gripper_objects[1], m.links.gripper_objects[2]};
}

}  // namespace

void hold_rigid_grasp(WorldState& m, const WorldParams& params, const GraspFrame& frame) {
  // Rigidly carried: the pads' load from the payload's motion, the normal force the motors'
  // squeeze. Below the creep onset the creep law is still, so nothing turns; above it, or with
  // anything near, the contacts take over again.
  const Eigen::Vector3d& axis = frame.axis;
  m.contact.held_payload = m.contact.stick.payload;
  const Eigen::Vector3d F = m.contact.stick.force_N;
  const double tau =
      (m.contact.stick.torque_com_Nm + (m.contact.stick.com_m - frame.centre).cross(F)).dot(axis);
  const double lambda = grasp_load_ratio(params.pad_friction, m.links.pad_mean_radius_m,
                                         2.0 * params.grip_force_N, F - F.dot(axis) * axis, tau);
  const btRigidBody& body = *m.stuck_body();
  if (lambda < 0.0 || lambda > params.creep_onset_load_ratio ||
      collider_near(m, body, false, stick_gap_m(body))) {
    release_rigid_grasp(m);
  }
}

bool settle_rigid_grasp(WorldState& m, const WorldParams& params, double lambda, double dt_s) {
  if (!params.grasp_stick_switching || !m.bodies.split) return false;
  // A grasp that sticks with margin, settled: carried rigidly from here (Stick).
  const btMultiBody& g = *m.bodies.grip->mb;
  const btRigidBody& body = *m.payloads[static_cast<std::size_t>(m.contact.held_payload)].body;
  const Eigen::Vector3d c = to_eigen(body.getCenterOfMassPosition());
  const Eigen::Vector3d v_rigid =
      m.bodies.grip_base_v +
      m.bodies.grip_base_omega.cross(c - m.bodies.grip_base_pose.translation());
  const bool settled = m.gripper.closing &&
                       std::abs(g.getJointVel(m.links.pad_links[0])) < kPadMovingSpeed &&
                       std::abs(g.getJointVel(m.links.pad_links[1])) < kPadMovingSpeed &&
                       lambda < kStickEnterShare * params.creep_onset_load_ratio &&
                       (to_eigen(body.getLinearVelocity()) - v_rigid).norm() < kSleepSpeed &&
                       (to_eigen(body.getAngularVelocity()) - m.bodies.grip_base_omega).norm() <
                           kSleepAngularSpeed &&
                       !collider_near(m, body, false, stick_gap_m(body));
  m.contact.stick.settle_s = settled ? m.contact.stick.settle_s + dt_s : 0.0;
  if (m.contact.stick.settle_s >= kStickSettleTime) {
    stick_payload(m, m.contact.held_payload);
    return true;
  }
  return false;
}

void release_rigid_grasp(WorldState& m) {
  if (!m.contact.stick.active) return;
  Payload& p = m.payloads[static_cast<std::size_t>(m.contact.stick.payload)];
  make_dynamic(p);
  p.body->setCollisionFlags(m.contact.stick.flags);
  m.bullet.dispatcher->stuck = nullptr;
  m.contact.stick.active = false;
  m.contact.stick.settle_s = 0.0;
}

void place_stuck_payload(WorldState& m) {
  btRigidBody& body = *m.stuck_body();
  const Eigen::Isometry3d T = m.bodies.grip_base_pose * m.contact.stick.T_base_com;
  const btTransform T_bt = to_bt(T);
  body.setWorldTransform(T_bt);
  body.setInterpolationWorldTransform(T_bt);
  body.setCenterOfMassTransform(T_bt);
  body.setLinearVelocity(to_bt(
      m.bodies.grip_base_v +
      m.bodies.grip_base_omega.cross(T.translation() - m.bodies.grip_base_pose.translation())));
  body.setAngularVelocity(to_bt(m.bodies.grip_base_omega));
}

void carried_payload_load(WorldState& m, const WorldParams& params, const Eigen::Vector3d& g,
                          const Eigen::Vector3d& origin, double dt_s, Eigen::Vector3d& f_on_gripper,
                          Eigen::Vector3d& tau_on_gripper) {
  // The stuck payload moves with the gripper: the pads' force on it is its rate of momentum
  // change minus its weight (its pad contacts are not solved); it pushes back on the gripper.
  const Payload& p = m.payloads[static_cast<std::size_t>(m.contact.stick.payload)];
  const BodyState& before = m.contact.stick.prev;
  const BodyState now = rigid_body_state(*p.body);
  const NetLoad load = net_load(before, now, p.spec.mass_kg, p.inertia_diag_kg_m2, g, dt_s);
  const Eigen::Vector3d& f = load.force_N;
  f_on_gripper += f;  // the payload's wrench on the gripper is -(f, tau)
  tau_on_gripper += load.torque_com_Nm + (before.com_m - origin).cross(f);
  m.contact.stick.force_N = f;
  m.contact.stick.torque_com_Nm = load.torque_com_Nm;
  m.contact.stick.com_m = before.com_m;
  m.contact.stick.prev = now;
  // the pads squeeze with the grip force each, plus half the load along the closing axis
  const Eigen::Vector3d axis = (m.bodies.grip->world_com_pose(m.links.pad_links[1]).translation() -
                                m.bodies.grip->world_com_pose(m.links.pad_links[0]).translation())
                                   .normalized();
  const double along = f.dot(axis);
  m.sensor.pad_normal_force_N = {params.grip_force_N + 0.5 * along,
                                 params.grip_force_N - 0.5 * along};
}

}  // namespace wabench::harness::detail
