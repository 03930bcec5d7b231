// The grasp creep law (creep_law.hpp).
#include "creep_law.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::harness::detail {
namespace {

// Creep law: 1 - lambda is floored at this (the rate is capped anyway).
constexpr double kCreepEps = 1e-3;

// Moves the pad-payload contact anchors on the payload back by the creep from T_old to T_bt:
// the material point L keeps its world place T_old L (its drift from the pad's anchor, which
// Bullet's anchor correction works off, is kept).
void keep_pad_anchors(WorldState& m, const btRigidBody& body, const btTransform& T_shift) {
  const int manifolds = m.bullet.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    btPersistentManifold* mf = m.bullet.dispatcher->getManifoldByIndexInternal(k);
    const bool payload_a = mf->getBody0() == &body;
    if (!payload_a && mf->getBody1() != &body) continue;
    const btCollisionObject* other = payload_a ? mf->getBody1() : mf->getBody0();
    if (other != m.links.gripper_objects[1] && other != m.links.gripper_objects[2]) continue;
    for (int j = 0; j < mf->getNumContacts(); ++j) {
      btManifoldPoint& pt = mf->getContactPoint(j);
      if (payload_a) {
        pt.m_localPointA = T_shift * pt.m_localPointA;
      } else {
        pt.m_localPointB = T_shift * pt.m_localPointB;
      }
    }
  }
}

}  // namespace

void creep_step(WorldState& m, const WorldParams& params, const GraspFrame& frame,
                const std::array<PadLoad, 2>& held, double lambda, double dt_s) {
  const double lambda0 = params.creep_onset_load_ratio;
  if (params.creep_rate_gain_rad_per_s <= 0.0 || lambda <= lambda0) return;
  const double rho = m.links.pad_mean_radius_m;
  const double n_sum = held[0].N + held[1].N;
  const double cap = params.pad_friction * n_sum;
  const Eigen::Vector3d& axis = frame.axis;
  const Eigen::Vector3d& centre = frame.centre;
  const Eigen::Vector3d g_f = (held[0].f + held[1].f) / cap;
  const double g_tau = (held[0].tau + held[1].tau) / (cap * rho);
  const double rate = std::min(
      params.creep_max_rate_rad_per_s,
      params.creep_rate_gain_rad_per_s * (lambda - lambda0) / std::max(kCreepEps, 1.0 - lambda));
  // Direction: normal to the limit surface, against the friction the pads exert (the payload
  // gives way to its load), scaled so a pure torque turns at `rate` and a pure force slides at
  // rate * rho_bar.
  const double g_norm = lambda;
  const double angle = -rate * dt_s * g_tau / g_norm;
  const Eigen::Vector3d shift = -rate * dt_s * rho * g_f / g_norm;
  // Move the payload relative to the pads (quasi-static: its velocity stays the pads'), about
  // the closing axis through the pads' midpoint, and move the pad-payload contact anchors on the
  // payload back by the creep (the contact slid: the anchor stays with the pad).
  btRigidBody& body = *m.payloads[static_cast<std::size_t>(m.contact.held_payload)].body;
  const Eigen::Isometry3d T_old = to_eigen(body.getWorldTransform());
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  D.translation() = centre - D.linear() * centre + shift;
  const Eigen::Isometry3d T_new = D * T_old;
  const btTransform T_bt = to_bt(T_new);
  body.setWorldTransform(T_bt);
  body.setCenterOfMassTransform(T_bt);
  keep_pad_anchors(m, body, T_bt.inverse() * to_bt(T_old));
  m.contact.creep_angle_rad += std::abs(angle);
}

}  // namespace wabench::harness::detail
