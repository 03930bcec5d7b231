// The World facade: the build steps in order, the step pipeline, and what a robot would report
// (world.hpp). The units: world_build, servo, wrench, grasp, creep_law, and the contact modes
// rigid_grasp, payload_sleep, arm_membership.
#include "harness/world/world.hpp"

#include <algorithm>
#include <cmath>

#include "grasp.hpp"
#include "payload_sleep.hpp"
#include "rigid_grasp.hpp"
#include "servo.hpp"
#include "world_build.hpp"
#include "world_state.hpp"
#include "wrench.hpp"

namespace wabench::harness {
namespace {

// A pad closer than this to fully closed is "no object" [m].
constexpr double kPadClosedMargin = 2e-3;

}  // namespace

World::World(const WorldParams& params)
    : params_(params), state_(std::make_unique<detail::WorldState>()), truth_(*state_) {
  params_.validate();
  detail::WorldState& m = *state_;
  detail::BuildPlan plan = detail::load_bodies(m, params_);
  detail::create_bullet_world(m, params_);
  detail::add_arm(m, plan);
  detail::add_split_gripper(m, plan);
  detail::locate_tool_frames(m, plan, params_);
  detail::set_start_pose(m, plan, params_);
  detail::set_pad_start(m, plan, params_);
  detail::attach_views(m, plan);
  detail::add_colliders(m, plan, params_);
  detail::add_arm_motors(m, plan, params_);
  detail::add_gripper_motors(m, plan, params_);
  detail::add_statics(m, params_);
  const PayloadSpec& spec = params_.payload;
  if (spec.start != PayloadStart::kNone) {
    add_payload(spec);
    if (spec.start == PayloadStart::kInGripper) set_gripper(true);
  }
  detail::init_sensor(m, params_);
}

World::~World() = default;

void World::set_speedl(const Vector6d& twist_base, double accel_m_per_s2) {
  detail::ArmServo& s = state_->servo;
  if (!twist_base.allFinite() || !std::isfinite(accel_m_per_s2) || accel_m_per_s2 <= 0.0) {
    s.twist_target_base.setZero();  // a bad command stops the arm, like a protective stop
    return;
  }
  s.twist_target_base = twist_base;
  s.accel_m_per_s2 = accel_m_per_s2;
}

void World::set_gripper(bool close) {
  detail::WorldState& m = *state_;
  if (!m.links.has_gripper || close == m.gripper.closing) return;
  detail::release_rigid_grasp(m);
  m.gripper.closing = close;
  // Restart from where the pads are, so an opening gripper lets go at once.
  const btMultiBody& g = *m.bodies.grip->mb;
  m.gripper.pad_setpoint_m =
      0.5 * (g.getJointPos(m.links.pad_links[0]) + g.getJointPos(m.links.pad_links[1]));
}

void World::set_gripper(bool close, double grip_force_N) {
  detail::WorldState& m = *state_;
  if (m.links.has_gripper && std::isfinite(grip_force_N)) {
    const double force = std::clamp(grip_force_N, 10.0, 125.0);
    if (force != params_.grip_force_N) detail::release_rigid_grasp(m);
    params_.grip_force_N = force;
    for (btMultiBodyJointMotor* motor : m.bodies.pad_motors) {
      motor->setMaxAppliedImpulse(params_.grip_force_N * params_.physics_dt_s);
    }
  }
  set_gripper(close);
}

int World::add_payload(const PayloadSpec& spec) {
  return detail::spawn_payload(*state_, params_, spec);
}

// The step pipeline: servos, the solve, kinematics, wrench, grasp (rigid carriage, creep law),
// sleep of resting payloads.
void World::step_physics() {
  detail::WorldState& m = *state_;
  const double dt = params_.physics_dt_s;
  detail::arm_servo_step(m, params_, dt);
  detail::gripper_servo_step(m, params_, dt);
  m.bullet.world->stepSimulation(dt, 0, dt);
  m.update_kinematics();
  detail::update_wrench(m, params_, dt);
  detail::grasp_step(m, params_, dt);
  detail::sleep_step(m, params_, dt);
  m.time_s += dt;
}

void World::step_control() {
  detail::WorldState& m = *state_;
  detail::SensorReading& sensor = m.sensor;
  const int steps = static_cast<int>(std::lround(params_.control_period_s / params_.physics_dt_s));
  // A 500 Hz sensor sample: the mean over the period's physics steps (sensor.wrench_sensor and
  // sensor.specific_force_sensor hold the last step's values until the end of the loop).
  Vector6d wrench_sum = Vector6d::Zero();
  Eigen::Vector3d specific_force_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < steps; ++i) {
    step_physics();
    wrench_sum += sensor.wrench_sensor;
    specific_force_sum += sensor.specific_force_sensor;
  }
  sensor.wrench_sensor = wrench_sum / static_cast<double>(steps);
  sensor.specific_force_sensor = specific_force_sum / static_cast<double>(steps);
  // pose snapshots for resting_on_support
  if (time_s() >= m.next_rest_snapshot_s) {
    for (auto& p : m.payloads) {
      p.rest_snapshot_older = p.rest_snapshot_newer;
      p.rest_snapshot_newer = detail::to_eigen(p.body->getWorldTransform());
      ++p.rest_snapshots;
    }
    m.next_rest_snapshot_s += detail::kRestWindow;
  }
}

double World::time_s() const {
  return state_->time_s;
}

Vector6d World::q_rad() const {
  Vector6d q;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    q[static_cast<Eigen::Index>(j)] =
        state_->bodies.arm.mb->getJointPos(state_->links.arm_links[j]);
  }
  return q;
}

Vector6d World::qd_rad_per_s() const {
  Vector6d qd;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    qd[static_cast<Eigen::Index>(j)] =
        state_->bodies.arm.mb->getJointVel(state_->links.arm_links[j]);
  }
  return qd;
}

const Vector6d& World::q_setpoint_rad() const {
  return state_->servo.q_setpoint_rad;
}

Eigen::Isometry3d World::tcp_pose_base() const {
  return state_->tcp_pose_base();
}

Eigen::Isometry3d World::sensor_pose_base() const {
  return state_->sensor_pose_base();
}

Vector6d World::tcp_twist_base() const {
  const detail::BodyState s = state_->bodies.grip->body_state(state_->links.flange_link);
  const Eigen::Vector3d p_tcp = tcp_pose_base().translation();
  Vector6d twist;
  twist.head<3>() = s.v_m_per_s + s.omega_rad_per_s.cross(p_tcp - s.com_m);
  twist.tail<3>() = s.omega_rad_per_s;
  return twist;
}

const Vector6d& World::wrench_sensor() const {
  return state_->sensor.wrench_sensor;
}

const Eigen::Vector3d& World::specific_force_sensor() const {
  return state_->sensor.specific_force_sensor;
}

GripperState World::gripper_state() const {
  const detail::WorldState& m = *state_;
  GripperState s;
  if (!m.links.has_gripper) return s;
  const btMultiBody& g = *m.bodies.grip->mb;
  const double q0 = g.getJointPos(m.links.pad_links[0]);
  const double q1 = g.getJointPos(m.links.pad_links[1]);
  const double speed = std::max(std::abs(g.getJointVel(m.links.pad_links[0])),
                                std::abs(g.getJointVel(m.links.pad_links[1])));
  s.width_m = m.links.stroke_m - q0 - q1;
  s.closing = m.gripper.closing;
  const double q = 0.5 * (q0 + q1);
  // Like a Robotiq status: stopped on an object (short of fully closed, setpoint ahead), or in
  // motion while the setpoint travels or a pad still moves.
  s.object_detected = m.gripper.closing && speed <= detail::kPadMovingSpeed &&
                      q < m.links.pad_upper_m - kPadClosedMargin &&
                      m.gripper.pad_setpoint_m > q + kPadClosedMargin;
  s.moving = !s.object_detected &&
             (speed > detail::kPadMovingSpeed || m.gripper.pad_setpoint_speed_m_per_s != 0.0);
  return s;
}

}  // namespace wabench::harness
