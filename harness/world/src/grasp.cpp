// The grasp stage of the step pipeline (grasp.hpp).
#include "grasp.hpp"

#include <vector>

#include "creep_law.hpp"
#include "rigid_grasp.hpp"

namespace wabench::harness::detail {
namespace {

// A payload is held when each pad presses it with more than this [N].
constexpr double kHeldNormalForce = 1.0;

// The pads' closing axis and midpoint; false when the pads' centres coincide.
bool grasp_frame(const WorldState& m, GraspFrame& frame) {
  const Eigen::Vector3d pad_c[2] = {
      m.bodies.grip->world_com_pose(m.links.pad_links[0]).translation(),
      m.bodies.grip->world_com_pose(m.links.pad_links[1]).translation()};
  Eigen::Vector3d axis = pad_c[1] - pad_c[0];
  if (axis.norm() < 1e-9) return false;
  axis.normalize();  // closing axis, left to right
  frame.axis = axis;
  frame.centre = 0.5 * (pad_c[0] + pad_c[1]);
  return true;
}

// Loads each pad puts on each payload (from the last solve's contact impulses).
std::vector<std::array<PadLoad, 2>> pad_loads(const WorldState& m, const GraspFrame& frame,
                                              double dt_s) {
  const Eigen::Vector3d& axis = frame.axis;
  const Eigen::Vector3d& centre = frame.centre;
  const std::size_t n = m.payloads.size();
  std::vector<std::array<PadLoad, 2>> loads(n);
  const int manifolds = m.bullet.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* mf = m.bullet.dispatcher->getManifoldByIndexInternal(k);
    const btCollisionObject* a = mf->getBody0();
    const btCollisionObject* b = mf->getBody1();
    int pad = -1;
    bool pad_is_a = false;
    for (int p = 0; p < 2; ++p) {
      const btCollisionObject* obj = m.links.gripper_objects[static_cast<std::size_t>(p) + 1];
      if (obj == a || obj == b) {
        pad = p;
        pad_is_a = obj == a;
      }
    }
    if (pad < 0) continue;
    const btCollisionObject* other = pad_is_a ? b : a;
    for (std::size_t i = 0; i < n; ++i) {
      if (m.payloads[i].body.get() != other) continue;
      PadLoad& load = loads[i][static_cast<std::size_t>(pad)];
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
  return loads;
}

}  // namespace

void grasp_step(WorldState& m, const WorldParams& params, double dt_s) {
  m.contact.held_payload = -1;
  if (!m.links.has_gripper || m.payloads.empty()) return;
  GraspFrame frame;
  if (!grasp_frame(m, frame)) return;
  if (m.contact.stick.active) {
    hold_rigid_grasp(m, params, frame);
    return;
  }
  // Loads each pad puts on each payload: normal force, tangential force, torque about the
  // closing axis through the pads' midpoint; a payload touching both pads is held.
  const std::vector<std::array<PadLoad, 2>> loads = pad_loads(m, frame, dt_s);
  for (std::size_t i = 0; i < loads.size(); ++i) {
    if (loads[i][0].N > kHeldNormalForce && loads[i][1].N > kHeldNormalForce) {
      m.contact.held_payload = static_cast<int>(i);
      break;
    }
  }
  if (m.contact.held_payload < 0) {
    m.contact.stick.settle_s = 0.0;
    return;
  }
  const std::array<PadLoad, 2>& held = loads[static_cast<std::size_t>(m.contact.held_payload)];
  const double n_sum = held[0].N + held[1].N;
  const double lambda = grasp_load_ratio(params.pad_friction, m.links.pad_mean_radius_m, n_sum,
                                         held[0].f + held[1].f, held[0].tau + held[1].tau);
  if (lambda < 0.0) return;
  if (settle_rigid_grasp(m, params, lambda, dt_s)) return;
  creep_step(m, params, frame, held, lambda, dt_s);
}

}  // namespace wabench::harness::detail
