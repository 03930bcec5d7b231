// The wrist wrench and accelerometer from the physics (wrench.hpp).
#include "wrench.hpp"

#include <algorithm>

#include "rigid_grasp.hpp"

namespace wabench::harness::detail {
namespace {

// The contact impulses on the gripper's bodies: subtracted from f_on_gripper and
// tau_on_gripper (lever arms about `origin`), the pads' normal impulses added to their normal
// forces. The carried payload's contacts are tracked, not solved, and skipped.
void subtract_contact_forces(WorldState& m, const Eigen::Vector3d& origin, double dt_s,
                             Eigen::Vector3d& f_on_gripper, Eigen::Vector3d& tau_on_gripper) {
  const btCollisionObject* stuck = m.stuck_body();
  std::array<double, 2>& pad_normal_force_N = m.sensor.pad_normal_force_N;
  const int manifolds = m.bullet.dispatcher->getNumManifolds();
  for (int k = 0; k < manifolds; ++k) {
    const btPersistentManifold* manifold = m.bullet.dispatcher->getManifoldByIndexInternal(k);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    if (stuck && (a == stuck || b == stuck)) continue;  // tracked, not solved
    const bool on_a = std::find(m.links.gripper_objects.begin(), m.links.gripper_objects.end(),
                                a) != m.links.gripper_objects.end();
    const bool on_b = std::find(m.links.gripper_objects.begin(), m.links.gripper_objects.end(),
                                b) != m.links.gripper_objects.end();
    if (on_a == on_b) continue;  // not touching the gripper, or internal to it
    const btCollisionObject* mine = on_a ? a : b;
    const int pad =
        mine == m.links.gripper_objects[1] ? 0 : (mine == m.links.gripper_objects[2] ? 1 : -1);
    for (int j = 0; j < manifold->getNumContacts(); ++j) {
      const btManifoldPoint& pt = manifold->getContactPoint(j);
      if (pad >= 0) pad_normal_force_N[static_cast<std::size_t>(pad)] += pt.m_appliedImpulse / dt_s;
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
}

}  // namespace

void update_wrench(WorldState& m, const WorldParams& params, double dt_s) {
  const MultiBodyView& view = *m.bodies.grip;
  const Eigen::Vector3d g(0.0, 0.0, -params.gravity_m_per_s2);
  const Eigen::Isometry3d T_com_sensor =
      m.links.T_body_com[static_cast<std::size_t>(view.tree_body(m.links.flange_link))].inverse() *
      m.links.T_flange_sensor;

  // Specific force of the sensor origin (a material point of the flange).
  const BodyState f0 = m.flange_prev;
  const BodyState f1 = view.body_state(m.links.flange_link);
  const Eigen::Vector3d lever0 = f0.R_world_com * T_com_sensor.translation();
  const Eigen::Vector3d lever1 = f1.R_world_com * T_com_sensor.translation();
  const Eigen::Vector3d v0 = f0.v_m_per_s + f0.omega_rad_per_s.cross(lever0);
  const Eigen::Vector3d v1 = f1.v_m_per_s + f1.omega_rad_per_s.cross(lever1);
  const Eigen::Matrix3d R_world_sensor1 = f1.R_world_com * T_com_sensor.linear();
  m.sensor.specific_force_sensor = R_world_sensor1.transpose() * ((v1 - v0) / dt_s - g);
  m.flange_prev = f1;
  if (m.links.wrench_links.empty()) return;

  // Lever arms about the sensor origin where the forces acted: the start of the step.
  const Eigen::Vector3d origin = f0.com_m + lever0;
  // Force and torque (about origin) the robot exerts on the gripper = rate of momentum change
  // of the gripper bodies minus gravity minus the contact forces on them.
  Eigen::Vector3d f_on_gripper = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau_on_gripper = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.links.wrench_links.size(); ++i) {
    const int link = m.links.wrench_links[i];
    m.wrench_now[i] = view.body_state(link);
    const BodyState& before = m.wrench_prev[i];
    const BodyState& now = m.wrench_now[i];
    const NetLoad load = net_load(before, now, view.mass(link), view.inertia(link), g, dt_s);
    f_on_gripper += load.force_N;
    tau_on_gripper += load.torque_com_Nm + (before.com_m - origin).cross(load.force_N);
  }
  m.sensor.pad_normal_force_N = {0.0, 0.0};
  if (m.contact.stick.active) {
    carried_payload_load(m, params, g, origin, dt_s, f_on_gripper, tau_on_gripper);
  }
  subtract_contact_forces(m, origin, dt_s, f_on_gripper, tau_on_gripper);
  m.wrench_prev.swap(m.wrench_now);
  // On the robot: the opposite, in sensor axes.
  const Eigen::Matrix3d R_world_sensor0 = f0.R_world_com * T_com_sensor.linear();
  m.sensor.wrench_sensor.head<3>() = -(R_world_sensor0.transpose() * f_on_gripper);
  m.sensor.wrench_sensor.tail<3>() = -(R_world_sensor0.transpose() * tau_on_gripper);
}

}  // namespace wabench::harness::detail
