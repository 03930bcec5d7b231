// The read-only ground truth of a World (WorldTruth, world.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "harness/world/world.hpp"
#include "world_state.hpp"

namespace wabench::harness {
namespace {

using detail::Payload;
using detail::to_eigen;

// touching within [m]
constexpr double kTouchDistance = 1e-3;

// Whether the manifold has a point closer than the margin (touching).
bool touching(const btPersistentManifold& manifold) {
  for (int j = 0; j < manifold.getNumContacts(); ++j) {
    if (manifold.getContactPoint(j).getDistance() < kTouchDistance) return true;
  }
  return false;
}

// Whether payload p is at rest and level (resting_on_support's (a) and (b)).
bool at_rest(const Payload& p, double tolerance_deg) {
  const btRigidBody& b = *p.body;
  const Eigen::Matrix3d R =
      to_eigen(b.getWorldTransform()).linear() * p.T_block_com.linear().transpose();
  const double tilt_deg = std::acos(std::clamp(R(2, 2), -1.0, 1.0)) * 180.0 / robot::kPi;
  if (tilt_deg >= tolerance_deg) return false;
  if (p.rest_snapshots < 2) {
    return b.getLinearVelocity().length() < detail::kRestSpeed &&
           b.getAngularVelocity().length() < detail::kRestAngularSpeed;
  }
  const Eigen::Isometry3d moved = p.rest_snapshot_older.inverse() * to_eigen(b.getWorldTransform());
  return moved.translation().norm() < detail::kRestDisplacement &&
         Eigen::AngleAxisd(moved.rotation()).angle() < detail::kRestRotation;
}

// What each payload touches: the bar, the table or the gripper, and the payloads below it.
struct PayloadContacts {
  std::vector<char> on_bar, on_table_or_gripper;
  std::vector<std::vector<int>> below;
};

PayloadContacts payload_contacts(const detail::WorldState& m) {
  const int n = static_cast<int>(m.payloads.size());
  PayloadContacts c;
  c.on_bar.assign(static_cast<std::size_t>(n), 0);
  c.on_table_or_gripper = c.on_bar;
  c.below.resize(static_cast<std::size_t>(n));
  auto toucher = [&](const btPersistentManifold& mf, const btCollisionObject* self) {
    return mf.getBody0() == self ? mf.getBody1() : mf.getBody0();
  };
  const int manifolds = m.bullet.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* mf = m.bullet.dispatcher->getManifoldByIndexInternal(k);
    if (!touching(*mf)) continue;
    for (int i = 0; i < n; ++i) {
      const btCollisionObject* self = m.payloads[static_cast<std::size_t>(i)].body.get();
      if (mf->getBody0() != self && mf->getBody1() != self) continue;
      const btCollisionObject* other = toucher(*mf, self);
      const std::size_t si = static_cast<std::size_t>(i);
      if (other == m.bullet.bar_object) {
        c.on_bar[si] = 1;
      } else if (other == m.bullet.table_object ||
                 std::find(m.links.gripper_objects.begin(), m.links.gripper_objects.end(), other) !=
                     m.links.gripper_objects.end()) {
        c.on_table_or_gripper[si] = 1;
      } else {
        for (int o = 0; o < n; ++o) {
          if (m.payloads[static_cast<std::size_t>(o)].body.get() == other &&
              m.payloads[static_cast<std::size_t>(o)].body->getWorldTransform().getOrigin().z() <
                  self->getWorldTransform().getOrigin().z()) {
            c.below[si].push_back(o);
          }
        }
      }
    }
  }
  return c;
}

}  // namespace

bool WorldTruth::has_payload() const {
  return !state_->payloads.empty();
}

int WorldTruth::payload_count() const {
  return static_cast<int>(state_->payloads.size());
}

PayloadTruth WorldTruth::payload_truth() const {
  return payload_truth(0);
}

PayloadTruth WorldTruth::payload_truth(int id) const {
  const detail::WorldState& m = *state_;
  PayloadTruth t;
  if (id < 0 || id >= static_cast<int>(m.payloads.size())) return t;
  const Payload& p = m.payloads[static_cast<std::size_t>(id)];
  const Eigen::Isometry3d T_world_com = to_eigen(p.body->getWorldTransform());
  t.T_base_block = T_world_com * p.T_block_com.inverse();
  Eigen::Isometry3d T_world_pads = m.bodies.grip->world_body_pose(m.links.flange_link);
  if (m.links.has_gripper) {
    T_world_pads.translation() =
        0.5 * (m.bodies.grip->world_com_pose(m.links.pad_links[0]).translation() +
               m.bodies.grip->world_com_pose(m.links.pad_links[1]).translation());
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

const std::array<double, 2>& WorldTruth::pad_normal_forces() const {
  return state_->sensor.pad_normal_force_N;
}

int WorldTruth::held_payload() const {
  return state_->contact.held_payload;
}

double WorldTruth::creep_angle_rad() const {
  return state_->contact.creep_angle_rad;
}

bool WorldTruth::grasp_rigid() const {
  return state_->contact.stick.active;
}

bool WorldTruth::payload_asleep(int id) const {
  const detail::WorldState& m = *state_;
  return id >= 0 && id < static_cast<int>(m.payloads.size()) &&
         m.payloads[static_cast<std::size_t>(id)].asleep;
}

bool WorldTruth::resting_on_support(int id, double tolerance_deg) const {
  const detail::WorldState& m = *state_;
  const int n = static_cast<int>(m.payloads.size());
  if (id < 0 || id >= n || !m.bullet.bar_object) return false;
  // supported[i]: i rests on the bar, directly or through a stack; filled from the bar up
  std::vector<char> supported(static_cast<std::size_t>(n), 0);
  // contacts of each payload: bar, table, gripper, other payloads (and which one lies below)
  const PayloadContacts c = payload_contacts(m);
  // a payload counts if at rest, level, clear of table and gripper, and on the bar or on a
  // counted payload (iterate to a fixed point: n passes settle any stack)
  for (int pass = 0; pass < n; ++pass) {
    for (int i = 0; i < n; ++i) {
      const std::size_t si = static_cast<std::size_t>(i);
      if (supported[si] || c.on_table_or_gripper[si] || !at_rest(m.payloads[si], tolerance_deg)) {
        continue;
      }
      bool ok = c.on_bar[si] != 0;
      for (int o : c.below[si]) ok = ok || supported[static_cast<std::size_t>(o)] != 0;
      supported[si] = ok ? 1 : 0;
    }
  }
  return supported[static_cast<std::size_t>(id)] != 0;
}

std::vector<MassPoint> WorldTruth::gripper_mass_points() const {
  const detail::WorldState& m = *state_;
  std::vector<MassPoint> out;
  for (int link : m.links.wrench_links) {
    out.push_back({m.bodies.grip->mass(link), m.bodies.grip->world_com_pose(link).translation()});
  }
  return out;
}

Vector6d WorldTruth::joint_feedback_wrench_sensor() const {
  const detail::WorldState& m = *state_;
  if (!m.bullet.feedback) return Vector6d::Zero();
  // Bullet: the spatial force across the sensor-mount joint in the gripper's CoM frame (top =
  // force, bottom = moment about the CoM), robot on gripper; on the robot it is the opposite.
  const Eigen::Vector3d f_com = to_eigen(m.bullet.feedback->m_reactionForces.m_topVec);
  const Eigen::Vector3d tau_com = to_eigen(m.bullet.feedback->m_reactionForces.m_bottomVec);
  const Eigen::Isometry3d T_com_sensor =
      m.links.T_body_com[static_cast<std::size_t>(m.bodies.grip->tree_body(m.links.gripper_link))]
          .inverse() *
      m.links.T_flange_sensor;
  // moment about the sensor origin, CoM axes
  const Eigen::Vector3d tau_sensor_com = tau_com + (-T_com_sensor.translation()).cross(f_com);
  Vector6d w;
  w.head<3>() = -(T_com_sensor.linear().transpose() * f_com);
  w.tail<3>() = -(T_com_sensor.linear().transpose() * tau_sensor_com);
  return w;
}

}  // namespace wabench::harness
