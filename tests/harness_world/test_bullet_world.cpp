// Oracle tests of the Bullet world: the simulated wrist wrench against the analytic static wrench
// (weight of everything beyond the sensor, r x f from the true poses), and speedl tracking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "harness/world/payload_generator.hpp"
#include "harness/world/world.hpp"
#ifdef WABENCH_HAVE_GRASP_ANALYSIS
#include "harness/analysis/grasp_friction.hpp"
#endif
#include "robot/model/ur5e_kinematics.hpp"

namespace wabench::harness {
namespace {

constexpr double kControlPeriodS = 0.002;

// The physics settings under test: the default (2 ms, 40 iterations, articulated warm starting)
// and a 1 ms / 50-iteration baseline known to hold a friction grasp, in both arm modes.
struct Setting {
  const char* name;
  ArmMode mode;
  double dt_s;
  int iterations;
  bool warm_starting;
};

const Setting kSettings[] = {
    {"Multibody2ms40it", ArmMode::kMultibody, 0.002, 40, true},
    {"Multibody1ms50it", ArmMode::kMultibody, 0.001, 50, false},
    {"Kinematic2ms40it", ArmMode::kKinematic, 0.002, 40, true},
    {"Kinematic1ms50it", ArmMode::kKinematic, 0.001, 50, false},
};

WorldParams params_for(const Setting& setting) {
  WorldParams params = WorldParams::defaults();
  params.arm_mode = setting.mode;
  params.physics_dt_s = setting.dt_s;
  params.solver_iterations = setting.iterations;
  params.articulated_warm_starting = setting.warm_starting;
  return params;
}

// gtest prints the setting by its name (gtest's spelling)
// NOLINTNEXTLINE(readability-identifier-naming)
void PrintTo(const Setting& setting, std::ostream* out) {
  *out << setting.name;
}

class BulletWorldPhysics : public ::testing::TestWithParam<Setting> {};

// The setting of the running test ("Multibody2ms40it"), for the printed figures.
std::string setting_label() {
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::size_t slash = name.rfind('/');
  return slash == std::string::npos ? std::string() : name.substr(slash + 1);
}

// Tool-down orientation turned by yaw about base z and then tilted by tilt about base x.
Eigen::Vector3d tool_down_rotvec(double yaw_rad, double tilt_rad) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(robot::kPi, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

// The analytic wrench on the robot of rigid bodies in pure translation with specific force
// s_base = a - g: each mass pushes with -m s at its CoM. Sensor axes, torque about its origin.
Vector6d analytic_translation_wrench(const World& world, bool with_payload,
                                     const Eigen::Vector3d& s_base) {
  const Eigen::Vector3d g = -s_base;
  const Eigen::Isometry3d T_base_sensor = world.sensor_pose_base();
  const Eigen::Vector3d origin = T_base_sensor.translation();
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  auto add = [&](double mass_kg, const Eigen::Vector3d& com_base_m) {
    f += mass_kg * g;
    tau += (com_base_m - origin).cross(mass_kg * g);
  };
  for (const MassPoint& body : world.truth().gripper_mass_points())
    add(body.mass_kg, body.com_base_m);
  if (with_payload) {
    const PayloadTruth truth = world.truth().payload_truth();
    add(truth.mass_kg, truth.com_base_m);
  }
  Vector6d w;
  w.head<3>() = T_base_sensor.linear().transpose() * f;
  w.tail<3>() = T_base_sensor.linear().transpose() * tau;
  return w;
}

// The analytic static wrench: weight of everything beyond the sensor and r x f.
Vector6d analytic_static_wrench(const World& world, bool with_payload) {
  return analytic_translation_wrench(world, with_payload,
                                     Eigen::Vector3d(0.0, 0.0, world.params().gravity_m_per_s2));
}

struct HoldCase {
  const char* name;
  Eigen::Vector3d tcp_position_base_m;
  Eigen::Vector3d tcp_rotvec_base_rad;
  Eigen::Vector3d com_offset_block_m;
  double grasp_point_m;
  bool pad_axis_horizontal;  // where the joint-feedback cross-check holds
};

struct HoldResult {
  Vector6d simulated = Vector6d::Zero();
  Vector6d analytic = Vector6d::Zero();
  Vector6d joint_feedback = Vector6d::Zero();
  double slip_m = 0.0;  // payload motion in the pad frame over the averaging window
};

HoldResult static_hold(const HoldCase& c, const WorldParams& base) {
  WorldParams params = base;
  params.start_tcp_position_base_m = c.tcp_position_base_m;
  params.start_tcp_rotvec_base_rad = c.tcp_rotvec_base_rad;
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = c.com_offset_block_m;
  params.payload.grasp_point_m = c.grasp_point_m;
  World world(params);
  const int settle_ticks = static_cast<int>(0.5 / kControlPeriodS);
  const int window_ticks = static_cast<int>(0.5 / kControlPeriodS);
  for (int i = 0; i < settle_ticks; ++i) world.step_control();
  HoldResult r;
  const Eigen::Vector3d p0 = world.truth().payload_truth().T_pads_block.translation();
  for (int i = 0; i < window_ticks; ++i) {
    world.step_control();
    r.simulated += world.wrench_sensor();
    r.analytic += analytic_static_wrench(world, true);
    r.joint_feedback += world.truth().joint_feedback_wrench_sensor();
  }
  r.simulated /= window_ticks;
  r.analytic /= window_ticks;
  r.joint_feedback /= window_ticks;
  r.slip_m = (world.truth().payload_truth().T_pads_block.translation() - p0).norm();
  return r;
}

void expect_wrench_near(const Vector6d& simulated, const Vector6d& analytic, const char* name) {
  const double f_err = (simulated.head<3>() - analytic.head<3>()).norm();
  const double t_err = (simulated.tail<3>() - analytic.tail<3>()).norm();
  // The largest errors measured over the settings and poses are 7.0e-6 N and 1.4e-6 N m
  // (multibody arm, 2 ms); the bounds keep a margin of about 3x. The physics is deterministic.
  const double f_tol = 2e-5;
  const double t_tol = 5e-6;
  std::printf(
      "%-18s %-28s |f| %8.4f N err %.2e N (tol %.2e) |tau| %7.4f N m err %.2e N m (tol %.2e)\n",
      setting_label().c_str(), name, analytic.head<3>().norm(), f_err, f_tol,
      analytic.tail<3>().norm(), t_err, t_tol);
  EXPECT_LE(f_err, f_tol) << name;
  EXPECT_LE(t_err, t_tol) << name;
}

TEST_P(BulletWorldPhysics, TcpPoseMatchesKinematicsAndStartPose) {
  const WorldParams params = params_for(GetParam());
  const World world(params);
  const Eigen::Isometry3d T_fk =
      robot::forward_kinematics(world.q_rad(), robot::gripper_flange_to_tcp());
  const Eigen::Isometry3d T = world.tcp_pose_base();
  EXPECT_LT((T.translation() - T_fk.translation()).norm(), 1e-9);
  EXPECT_LT((T.linear() - T_fk.linear()).norm(), 1e-9);
  EXPECT_LT((T.translation() - params.start_tcp_position_base_m).norm(), 1e-6);
  // tool pointing down: TCP z along -base z
  EXPECT_LT((T.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  // the bare arm (no gripper) keeps the same TCP, and tracks speedl
  WorldParams bare = params;
  bare.gripper_enabled = false;
  World arm(bare);
  EXPECT_LT((arm.tcp_pose_base().translation() - T.translation()).norm(), 1e-9);
  EXPECT_TRUE(arm.truth().gripper_mass_points().empty());
  Vector6d twist = Vector6d::Zero();
  twist[2] = -0.05;
  arm.set_speedl(twist, 1.0);
  for (int i = 0; i < 100; ++i) arm.step_control();
  EXPECT_NEAR(arm.tcp_twist_base()[2], -0.05, 5e-4);
  EXPECT_LT((arm.tcp_pose_base().translation() -
             robot::forward_kinematics(arm.q_rad(), robot::gripper_flange_to_tcp()).translation())
                .norm(),
            1e-6);
}

// Same parameters, same trajectory, bit for bit: trials are reproducible from their config.
TEST_P(BulletWorldPhysics, RunsAreDeterministic) {
  WorldParams params = params_for(GetParam());
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  Vector6d twist;
  twist << 0.1, 0.05, -0.02, 0.0, 0.0, 0.2;
  auto run = [&]() {
    World world(params);
    for (int i = 0; i < 200; ++i) {
      if (i == 50) world.set_speedl(twist, 2.0);
      world.step_control();
    }
    return std::make_pair(world.truth().payload_truth().T_base_block.matrix(),
                          world.wrench_sensor());
  };
  const auto a = run();
  const auto b = run();
  EXPECT_TRUE(a.first == b.first);
  EXPECT_TRUE(a.second == b.second);
}

TEST_P(BulletWorldPhysics, StaticGripperWithoutPayloadMatchesAnalytic) {
  World world(params_for(GetParam()));
  for (int i = 0; i < 250; ++i) world.step_control();
  Vector6d sim = Vector6d::Zero(), an = Vector6d::Zero();
  for (int i = 0; i < 250; ++i) {
    world.step_control();
    sim += world.wrench_sensor();
    an += analytic_static_wrench(world, false);
  }
  expect_wrench_near(sim / 250.0, an / 250.0, "gripper only");
  // the accelerometer reads +g along the axis pointing up (tool z points down)
  EXPECT_NEAR(world.specific_force_sensor().z(), -9.81, 1e-3);
}

TEST_P(BulletWorldPhysics, StaticHoldMatchesAnalyticWrench) {
  const WorldParams params = params_for(GetParam());
  const HoldCase cases[] = {
      {"centred, start pose", Eigen::Vector3d(0.0, 0.68, 0.10), tool_down_rotvec(0.0, 0.0),
       Eigen::Vector3d::Zero(), 0.0, true},
      {"r = (-85, 0, 0) mm, start", Eigen::Vector3d(0.0, 0.68, 0.10), tool_down_rotvec(0.0, 0.0),
       Eigen::Vector3d(-0.085, 0.0, 0.0), 0.0, true},
      {"r = (50, 5, -8) mm, yaw 90", Eigen::Vector3d(0.133, 0.492, 0.2446),
       tool_down_rotvec(robot::kPi / 2.0, 0.0), Eigen::Vector3d(0.050, 0.005, -0.008), 0.030, true},
      {"r = (-60, 0, 5) mm, tilt 20", Eigen::Vector3d(-0.30, 0.40, 0.20),
       tool_down_rotvec(0.3, 20.0 * robot::kPi / 180.0), Eigen::Vector3d(-0.060, 0.0, 0.005),
       -0.020, false},
  };
  for (const HoldCase& c : cases) {
    const HoldResult r = static_hold(c, params);
    expect_wrench_near(r.simulated, r.analytic, c.name);
    EXPECT_LT(r.slip_m, 1e-4) << c.name;
    if (params.arm_mode != ArmMode::kMultibody) continue;  // no joint at the sensor there
    // btMultiBodyJointFeedback as the static cross-check (misses motor and gear forces, so
    // only with the pad axis horizontal)
    const Vector6d jf_err = r.joint_feedback - r.analytic;
    std::printf("%-18s %-28s joint feedback err |f| %.2e N |tau| %.2e N m; slip %.2e m\n",
                setting_label().c_str(), c.name, jf_err.head<3>().norm(), jf_err.tail<3>().norm(),
                r.slip_m);
    if (c.pad_axis_horizontal) {
      EXPECT_LT(jf_err.head<3>().norm(), 0.01) << c.name;
      EXPECT_LT(jf_err.tail<3>().norm(), 0.01) << c.name;
    }
  }
}

// speedl: a constant twist is tracked with < 1 % steady-state error (true TCP twist from the
// physics), with a gripped off-centre payload on the arm.
TEST_P(BulletWorldPhysics, SpeedlTracksConstantTwist) {
  WorldParams params = params_for(GetParam());
  params.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.50, 0.25);
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  World world(params);
  for (int i = 0; i < 100; ++i) world.step_control();  // grasp
  const Eigen::Vector3d p_pads0 = world.truth().payload_truth().T_pads_block.translation();
  Vector6d twist;
  twist << 0.10, -0.05, 0.04, 0.0, 0.0, 0.3;
  world.set_speedl(twist, 1.0);
  for (int i = 0; i < 150; ++i) world.step_control();  // ramp (0.1 s at 1 m/s^2) and settle
  Vector6d mean = Vector6d::Zero();
  const int ticks = 250;
  for (int i = 0; i < ticks; ++i) {
    world.step_control();
    mean += world.tcp_twist_base();
  }
  mean /= ticks;
  const double v_err = (mean.head<3>() - twist.head<3>()).norm() / twist.head<3>().norm();
  const double w_err = (mean.tail<3>() - twist.tail<3>()).norm() / twist.tail<3>().norm();
  std::printf("%-18s speedl steady-state error: linear %.3e, angular %.3e (relative)\n",
              setting_label().c_str(), v_err, w_err);
  EXPECT_LT(v_err, 0.01);
  EXPECT_LT(w_err, 0.01);
  // the payload stays in the grasp while the arm moves
  EXPECT_TRUE(world.gripper_state().object_detected);
  const double slip_m = (world.truth().payload_truth().T_pads_block.translation() - p_pads0).norm();
  std::printf("%-18s payload slip in the pads over the move %.2e m\n", setting_label().c_str(),
              slip_m);
  EXPECT_LT(slip_m, 2e-4);
}

// Newton-Euler part of the reading: while speedl ramps a pure translation at 2 m/s^2 the
// wrench is -m s per body (s = a - g, from the true specific force), and the accelerometer reads
// s. Averaged over the ramp, within 5e-3 N and 1e-3 N m (measured at most 3.3e-3 N and
// 6.7e-4 N m, multibody arm at 2 ms).
TEST_P(BulletWorldPhysics, AcceleratingTranslationMatchesNewtonEuler) {
  WorldParams params = params_for(GetParam());
  params.start_tcp_position_base_m = Eigen::Vector3d(0.1, 0.50, 0.25);
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  World world(params);
  for (int i = 0; i < 250; ++i) world.step_control();
  Vector6d twist = Vector6d::Zero();
  twist[0] = -0.3;
  twist[1] = 0.2;
  const double accel = 2.0;
  world.set_speedl(twist, accel);
  const double ramp_s = twist.head<3>().norm() / accel;
  const int ticks = static_cast<int>(ramp_s / kControlPeriodS);
  Vector6d sim = Vector6d::Zero(), an = Vector6d::Zero();
  Eigen::Vector3d s_mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < ticks - 2; ++i) {
    world.step_control();
    if (i < 10) continue;  // skip the onset of the ramp
    const Eigen::Vector3d s_base =
        world.sensor_pose_base().linear() * world.specific_force_sensor();
    sim += world.wrench_sensor();
    an += analytic_translation_wrench(world, true, s_base);
    s_mean += s_base;
    ++n;
  }
  sim /= n;
  an /= n;
  s_mean /= n;
  const Eigen::Vector3d a_expected = accel * twist.head<3>().normalized();
  std::printf("%-18s ramp: mean a - g = (%.4f %.4f %.4f), expected (%.4f %.4f %.4f)\n",
              setting_label().c_str(), s_mean.x(), s_mean.y(), s_mean.z(), a_expected.x(),
              a_expected.y(), a_expected.z() + 9.81);
  EXPECT_LT((s_mean - a_expected - Eigen::Vector3d(0.0, 0.0, 9.81)).norm(), 0.02 * accel);
  const double f_err = (sim.head<3>() - an.head<3>()).norm();
  const double t_err = (sim.tail<3>() - an.tail<3>()).norm();
  std::printf("%-18s ramp: wrench err |f| %.2e N of %.3f, |tau| %.2e N m of %.4f\n",
              setting_label().c_str(), f_err, an.head<3>().norm(), t_err, an.tail<3>().norm());
  EXPECT_LE(f_err, 5e-3);
  EXPECT_LE(t_err, 1e-3);
}

// Under a back-and-forth acceleration profile, the dynamic part of the wrench (minus its static
// mean) is m a and r x (m a) of the bodies beyond the sensor within 5 % rms of that part.
TEST_P(BulletWorldPhysics, DynamicWrenchMatchesInertialLoadWithin5PercentRms) {
  WorldParams params = params_for(GetParam());
  params.start_tcp_position_base_m = Eigen::Vector3d(0.1, 0.50, 0.25);
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  World world(params);
  for (int i = 0; i < 250; ++i) world.step_control();
  const auto s_base = [&] {
    return Eigen::Vector3d(world.sensor_pose_base().linear() * world.specific_force_sensor());
  };
  const Vector6d sim_static = world.wrench_sensor();
  const Vector6d an_static = analytic_translation_wrench(world, true, s_base());
  double err2 = 0.0, dyn2 = 0.0;
  for (int i = 0; i < 600; ++i) {
    Vector6d twist = Vector6d::Zero();
    twist[0] = ((i / 150) % 2 == 0) ? 0.2 : -0.2;
    twist[2] = ((i / 100) % 2 == 0) ? 0.1 : -0.1;
    world.set_speedl(twist, 2.0);
    world.step_control();
    const Vector6d dyn_sim = world.wrench_sensor() - sim_static;
    const Vector6d dyn_an = analytic_translation_wrench(world, true, s_base()) - an_static;
    err2 += (dyn_sim - dyn_an).squaredNorm();
    dyn2 += dyn_an.squaredNorm();
  }
  const double ratio = std::sqrt(err2 / dyn2);
  std::printf("%-18s dynamic wrench: rms error / rms dynamic part = %.4f\n",
              setting_label().c_str(), ratio);
  EXPECT_GT(dyn2, 0.0);
  EXPECT_LT(ratio, 0.05);
}

// The commanded twist ramps at the requested acceleration, the joint speed limit holds.
TEST_P(BulletWorldPhysics, SpeedlRespectsAccelerationAndJointSpeedLimits) {
  WorldParams params = params_for(GetParam());
  params.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.50, 0.25);
  World world(params);
  Vector6d twist = Vector6d::Zero();
  twist[0] = 0.2;
  world.set_speedl(twist, 0.5);
  for (int i = 0; i < 100; ++i) world.step_control();  // 0.2 s: half of the 0.4 s ramp
  EXPECT_NEAR(world.tcp_twist_base()[0], 0.1, 0.005);
  twist.setZero();
  twist[5] = 10.0;  // far beyond 180 deg/s on wrist 3
  world.set_speedl(twist, 100.0);
  for (int i = 0; i < 250; ++i) {
    world.step_control();
    EXPECT_LE(world.qd_rad_per_s().cwiseAbs().maxCoeff(), params.joint_speed_max_rad_s * 1.01);
  }
}

// The gripper closes on a block lying on the table, detects it, lifts it and lets it go.
TEST_P(BulletWorldPhysics, GripperGraspsLiftsAndReleases) {
  WorldParams params = params_for(GetParam());
  params.payload.start = PayloadStart::kOnTable;
  params.payload.table_position_base_m = Eigen::Vector3d(0.0, 0.68, 0.0);
  params.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.68, -0.013);
  World world(params);
  EXPECT_NEAR(world.gripper_state().width_m, 0.140, 1e-9);
  EXPECT_FALSE(world.gripper_state().object_detected);
  world.set_gripper(true);
  for (int i = 0; i < 400; ++i) world.step_control();  // 50 mm per pad at 0.1 m/s, then settle
  GripperState g = world.gripper_state();
  EXPECT_TRUE(g.object_detected);
  EXPECT_FALSE(g.moving);
  EXPECT_NEAR(g.width_m, 0.040, 0.002);
  Vector6d up = Vector6d::Zero();
  up[2] = 0.1;
  world.set_speedl(up, 1.0);
  for (int i = 0; i < 250; ++i) world.step_control();
  world.set_speedl(Vector6d::Zero(), 1.0);
  for (int i = 0; i < 100; ++i) world.step_control();
  const PayloadTruth lifted = world.truth().payload_truth();
  EXPECT_GT(lifted.com_base_m.z(), params.table_top_z_m + 0.06);
  // released, the block falls back on the table and comes to rest there
  world.set_gripper(false);
  for (int i = 0; i < 500; ++i) world.step_control();
  g = world.gripper_state();
  EXPECT_FALSE(g.object_detected);
  EXPECT_NEAR(g.width_m, 0.140, 1e-3);
  const PayloadTruth dropped = world.truth().payload_truth();
  EXPECT_NEAR(dropped.T_base_block.translation().z(), params.table_top_z_m + 0.020, 2e-3);
  EXPECT_LT(dropped.velocity_base_m_per_s.norm(), 1e-2);
}

// The pads squeeze with the grip force (force-limited motors), and the pad-object friction
// decides whether the grasp holds: mu 0.8 holds the 1 kg block, mu 0.02 (4 N of friction for
// 9.81 N of weight) lets it slide out.
TEST_P(BulletWorldPhysics, GripForceAndFrictionDecideTheGrasp) {
  for (const double mu : {0.8, 0.02}) {
    WorldParams params = params_for(GetParam());
    params.payload.start = PayloadStart::kInGripper;
    params.grip_force_N = 100.0;
    params.pad_friction = mu;
    World world(params);
    const Eigen::Vector3d p0 = world.truth().payload_truth().T_pads_block.translation();
    double force_sum_N = 0.0;
    int n = 0;
    for (int i = 0; i < 250; ++i) {
      world.step_control();
      if (i >= 100) {
        force_sum_N += world.truth().pad_normal_forces()[0] + world.truth().pad_normal_forces()[1];
        ++n;
      }
    }
    const double slip_m = (world.truth().payload_truth().T_pads_block.translation() - p0).norm();
    const double mean_force_N = force_sum_N / (2.0 * n);
    std::printf("%-18s mu %.2f: mean pad normal force %.2f N, slip %.2e m\n",
                setting_label().c_str(), mu, mean_force_N, slip_m);
    if (mu > 0.5) {
      EXPECT_NEAR(mean_force_N, params.grip_force_N, 0.02 * params.grip_force_N);
      EXPECT_LT(slip_m, 1e-3);
    } else {
      EXPECT_GT(slip_m, 0.01);
    }
  }
}

// Drives the TCP to p_target_base (tool down) with speedl under proportional control, like a
// simple trajectory layer would; false if not reached within timeout_s.
bool move_to(World& world, const Eigen::Vector3d& p_target_base, double timeout_s) {
  const Eigen::Matrix3d R_target =
      Eigen::AngleAxisd(robot::kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double v_max = 0.25;
  for (double t = 0.0; t < timeout_s; t += kControlPeriodS) {
    const Eigen::Isometry3d T = world.tcp_pose_base();
    const Eigen::Vector3d err = p_target_base - T.translation();
    if (err.norm() < 2e-4) {
      world.set_speedl(Vector6d::Zero(), 2.0);
      for (int i = 0; i < 50; ++i) world.step_control();
      return true;
    }
    Vector6d twist;
    Eigen::Vector3d v = 5.0 * err;
    if (v.norm() > v_max) v *= v_max / v.norm();
    const Eigen::AngleAxisd rot(R_target * T.linear().transpose());
    twist.head<3>() = v;
    twist.tail<3>() = 5.0 * rot.angle() * rot.axis();
    world.set_speedl(twist, 2.0);
    world.step_control();
  }
  return false;
}

// The whole pick and place the controller will run, with the ideal correction: grasp the
// off-centre block on the table, lift, carry it to the bar, put the CoM (not the TCP) over the
// bar, release, retreat. The block balances on the bar.
TEST_P(BulletWorldPhysics, PickAndPlaceWithCorrectionBalancesOnTheBar) {
  WorldParams params = params_for(GetParam());
  params.payload.start = PayloadStart::kOnTable;
  params.payload.table_position_base_m = Eigen::Vector3d(0.0, 0.68, 0.0);
  params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  params.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.68, 0.05);
  World world(params);
  const double grasp_z = params.table_top_z_m + 0.5 * params.payload.size_m.z();
  ASSERT_TRUE(move_to(world, Eigen::Vector3d(0.0, 0.68, grasp_z), 2.0));
  world.set_gripper(true);
  for (int i = 0; i < 400 && !world.gripper_state().object_detected; ++i) world.step_control();
  ASSERT_TRUE(world.gripper_state().object_detected);
  const Eigen::Vector3d r_base =
      world.truth().payload_truth().com_base_m - world.tcp_pose_base().translation();
  const Eigen::Vector3d p_place(params.bar_center_xy_base_m.x() - r_base.x(),
                                params.bar_center_xy_base_m.y() - r_base.y(),
                                params.bar_top_z_m + 0.5 * params.payload.size_m.z() + 0.001);
  ASSERT_TRUE(move_to(world, Eigen::Vector3d(0.0, 0.68, 0.15), 3.0));
  ASSERT_TRUE(move_to(world, p_place + Eigen::Vector3d(0.0, 0.0, 0.10), 5.0));
  ASSERT_TRUE(move_to(world, p_place, 2.0));
  EXPECT_TRUE(world.gripper_state().object_detected);  // still held after transport
  world.set_gripper(false);
  for (int i = 0; i < 400 && world.gripper_state().width_m < 0.08; ++i) world.step_control();
  ASSERT_TRUE(move_to(world, p_place + Eigen::Vector3d(0.0, 0.0, 0.10), 2.0));
  for (int i = 0; i < 500; ++i) world.step_control();
  const PayloadTruth t = world.truth().payload_truth();
  const double tilt_rad = std::acos(std::clamp(t.T_base_block.linear()(2, 2), -1.0, 1.0));
  const double com_error_m = std::abs(t.com_base_m.x() - params.bar_center_xy_base_m.x());
  std::printf("%-18s placed: CoM %.2f mm from the bar centre line, tilt %.3f deg, t = %.2f s\n",
              setting_label().c_str(), com_error_m * 1e3, tilt_rad * 180.0 / robot::kPi,
              world.time_s());
  EXPECT_LT(com_error_m, 0.5 * params.bar_width_m);
  EXPECT_LT(tilt_rad, robot::kPi / 180.0);
  EXPECT_LT(t.velocity_base_m_per_s.norm(), 1e-3);
}

// Whether a block placed across the narrow bar balances is decided by the physics: with its
// CoM over the bar it stays, 85 mm off it topples.
TEST_P(BulletWorldPhysics, BlockOnBarBalancesOnlyWithComOverTheBar) {
  for (const bool com_over_bar : {true, false}) {
    WorldParams params = params_for(GetParam());
    params.payload.start = PayloadStart::kOnTable;
    params.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
    const double shift = com_over_bar ? 0.085 : 0.0;
    params.payload.table_position_base_m = Eigen::Vector3d(params.bar_center_xy_base_m.x() + shift,
                                                           params.bar_center_xy_base_m.y(), 0.0);
    World world(params);
    const Eigen::Vector3d com0 = world.truth().payload_truth().com_base_m;
    if (com_over_bar) {
      EXPECT_NEAR(com0.x(), params.bar_center_xy_base_m.x(), 1e-9);
    }
    for (int i = 0; i < 750; ++i) world.step_control();
    const PayloadTruth t = world.truth().payload_truth();
    const double tilt_rad = std::acos(std::clamp(t.T_base_block.linear()(2, 2), -1.0, 1.0));
    std::printf("%-18s CoM over bar %d: tilt after 1.5 s %.2f deg\n", setting_label().c_str(),
                com_over_bar ? 1 : 0, tilt_rad * 180.0 / robot::kPi);
    if (com_over_bar) {
      EXPECT_LT(tilt_rad, 0.5 * robot::kPi / 180.0);
      EXPECT_LT((t.com_base_m - com0).norm(), 1e-3);
    } else {
      EXPECT_GT(tilt_rad, 10.0 * robot::kPi / 180.0);
    }
  }
}

// Rotation of an off-centre 1 kg block (80 mm, 100 N unless given) held 1 s with pad friction
// mu [rad].
double hold_rotation_rad(const WorldParams& base, double mu, double lever_m = 0.080,
                         double grip_N = 100.0) {
  WorldParams params = base;
  params.payload.start = PayloadStart::kInGripper;
  params.payload.com_offset_block_m = Eigen::Vector3d(lever_m, 0.0, 0.0);
  params.grip_force_N = grip_N;
  params.pad_friction = mu;
  World world(params);
  for (int i = 0; i < 50; ++i) world.step_control();  // close and load
  const Eigen::Matrix3d R0 = world.truth().payload_truth().T_pads_block.linear();
  for (int i = 0; i < 500; ++i) world.step_control();
  const Eigen::Matrix3d R1 = world.truth().payload_truth().T_pads_block.linear();
  return Eigen::AngleAxisd(R0.transpose() * R1).angle();
}

// Smallest pad friction that holds the block (rotation < 1 deg over 1 s), by bisection.
double stick_threshold(const WorldParams& params, double lever_m = 0.080, double grip_N = 100.0,
                       double lo = 0.02, double hi = 1.0, int steps = 7) {
  for (int i = 0; i < steps; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (hold_rotation_rad(params, mid, lever_m, grip_N) < robot::kPi / 180.0) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

// The faster settings must not change the grasp: the stick threshold of the off-centre hold at
// the default 2 ms / 40 iterations with warm starting equals the 1 ms / 50-iteration baseline's
// (a faster setting is accepted only if the threshold stays), in both arm modes.
TEST(BulletWorld, StickThresholdMatchesTheBaseline) {
  for (const ArmMode mode : {ArmMode::kKinematic, ArmMode::kMultibody}) {
    const Setting baseline{"baseline", mode, 0.001, 50, false};
    const Setting fast{"default", mode, 0.002, 40, true};
    // Bullet's own grasp: the URDF's pad, no creep law
    auto corner_pads = [](WorldParams p) {
      p.pad_footprint_scale = 1.0;
      p.creep_rate_gain_rad_per_s = 0.0;
      return p;
    };
    const double mu_baseline = stick_threshold(corner_pads(params_for(baseline)));
    const double mu_fast = stick_threshold(corner_pads(params_for(fast)));
    std::printf("%s arm: stick threshold mu %.3f at 1 ms / 50 it, %.3f at 2 ms / 40 it + warm\n",
                mode == ArmMode::kKinematic ? "kinematic" : "multibody", mu_baseline, mu_fast);
    EXPECT_NEAR(mu_fast, mu_baseline, 0.03);
#ifdef WABENCH_HAVE_GRASP_ANALYSIS
    // Bullet's pads touch at their four corners: the threshold lies between the elliptic limit
    // surface with the corner radius and the linear bound f + tau / rho_corner <= mu N; a real
    // uniform-pressure pad (the elliptic model with its mean radius) needs more friction.
    const double pad_length_m = 0.038, pad_width_m = 0.022, weight_N = 9.81;
    const double k = corner_contact_torsion_ratio(pad_length_m, pad_width_m);
    const double rho_corner_m = 0.5 * std::hypot(pad_length_m, pad_width_m);
    const PayloadLoad load{1.0, 0.080, weight_N};
    const double mu_elliptic_corner =
        slip_threshold_mu(TwoPadGrasp{100.0, k * pad_length_m, k * pad_width_m}, load);
    const double mu_linear_corner = 0.5 * weight_N * (1.0 + 0.080 / rho_corner_m) / 100.0;
    const double mu_uniform_pad =
        slip_threshold_mu(TwoPadGrasp{100.0, pad_length_m, pad_width_m}, load);
    std::printf("  analytic: corner contacts %.3f (elliptic) .. %.3f (linear); uniform pad %.3f\n",
                mu_elliptic_corner, mu_linear_corner, mu_uniform_pad);
    EXPECT_GT(mu_fast, 0.95 * mu_elliptic_corner);
    EXPECT_LT(mu_fast, 1.05 * mu_linear_corner);
    // The calibrated footprint (the default) moves the threshold from 38 % below the
    // uniform-pressure pad's to within a few per cent of it (GraspSlipThresholdMatchesModel).
    WorldParams calibrated = params_for(fast);
    calibrated.creep_rate_gain_rad_per_s = 0.0;
    const double mu_calibrated = stick_threshold(calibrated);
    std::printf("  footprint x %.3f: threshold %.3f (uniform pad %.3f)\n",
                calibrated.pad_footprint_scale, mu_calibrated, mu_uniform_pad);
    EXPECT_LT(std::abs(mu_calibrated / mu_uniform_pad - 1.0), 0.2);
    EXPECT_LT(std::abs(mu_calibrated - mu_uniform_pad), std::abs(mu_fast - mu_uniform_pad));
#endif
  }
}

#ifdef WABENCH_HAVE_GRASP_ANALYSIS
// The real pad of the URDF (2F-140 class): 38 mm along the block, 22 mm across.
constexpr double kPadLengthM = 0.038;
constexpr double kPadWidthM = 0.022;

double model_slip_mu(double lever_m, double grip_N) {
  return slip_threshold_mu(TwoPadGrasp{grip_N, kPadLengthM, kPadWidthM},
                           PayloadLoad{1.0, lever_m, 9.81});
}

// Default physics with the creep law off: the gross-slip threshold of the calibrated pad.
WorldParams no_creep(int iterations) {
  WorldParams p = WorldParams::defaults();
  p.creep_rate_gain_rad_per_s = 0.0;
  p.solver_iterations = iterations;
  return p;
}

// Grasp and slip: the simulated gross-slip threshold (smallest mu that holds an off-centre 1 kg
// block to < 1 deg over 1 s, creep law off) lies within 5 % of the pad friction model
// (uniform-pressure pads, elliptic limit surface) at three loads, and moves < 5 % when the solver
// iterations go from 40 to 200 (measured: within 3.1 % and -3.1 %).
TEST(BulletWorld, GraspSlipThresholdMatchesPadFrictionModel) {
  struct Load {
    double lever_m, grip_N;
  };
  for (const Load& load : {Load{0.080, 100.0}, Load{0.050, 100.0}, Load{0.080, 60.0}}) {
    const double model = model_slip_mu(load.lever_m, load.grip_N);
    const double sim =
        stick_threshold(no_creep(40), load.lever_m, load.grip_N, 0.5 * model, 1.5 * model, 6);
    std::printf("slip threshold %2.0f mm / %3.0f N: sim %.3f, model %.3f (%+.1f %%)\n",
                load.lever_m * 1e3, load.grip_N, sim, model, 100.0 * (sim / model - 1.0));
    EXPECT_LT(std::abs(sim / model - 1.0), 0.05);
  }
  const double model = model_slip_mu(0.080, 100.0);
  const double sim40 = stick_threshold(no_creep(40), 0.080, 100.0, 0.5 * model, 1.5 * model, 6);
  const double sim200 = stick_threshold(no_creep(200), 0.080, 100.0, 0.5 * model, 1.5 * model, 6);
  std::printf("slip threshold 80 mm / 100 N: %.3f at 40 iterations, %.3f at 200 (%+.1f %%)\n",
              sim40, sim200, 100.0 * (sim200 / sim40 - 1.0));
  EXPECT_LT(std::abs(sim200 / sim40 - 1.0), 0.05);
}

// Creep rate [rad/s] of the 80 mm / 100 N hold at pad friction mu over 2 s (after 0.1 s of
// closing and loading), default physics but the solver iterations. With wrench_error set: the
// error of the mean wrench over the last 0.1 s against the analytic static wrench of the true
// (creeping) pose, [|f| N, |tau| N m].
double creep_rate_rad_per_s(double mu, int iterations, Eigen::Vector2d* wrench_error = nullptr) {
  WorldParams p = WorldParams::defaults();
  p.solver_iterations = iterations;
  p.payload.start = PayloadStart::kInGripper;
  p.payload.com_offset_block_m = Eigen::Vector3d(0.080, 0.0, 0.0);
  p.pad_friction = mu;
  World world(p);
  for (int i = 0; i < 50; ++i) world.step_control();
  const Eigen::Matrix3d R0 = world.truth().payload_truth().T_pads_block.linear();
  const double seconds = 2.0;
  const int ticks = static_cast<int>(seconds / kControlPeriodS);
  Vector6d sim = Vector6d::Zero(), an = Vector6d::Zero();
  for (int i = 0; i < ticks; ++i) {
    world.step_control();
    if (i >= ticks - 50) {
      sim += world.wrench_sensor();
      an += analytic_static_wrench(world, true);
    }
  }
  if (wrench_error) {
    const Vector6d err = (sim - an) / 50.0;
    *wrench_error = Eigen::Vector2d(err.head<3>().norm(), err.tail<3>().norm());
  }
  const Eigen::Matrix3d R1 = world.truth().payload_truth().T_pads_block.linear();
  return Eigen::AngleAxisd(R0.transpose() * R1).angle() / seconds;
}

// Inside the band between gross slip (model mu_slip) and the creep onset (mu_slip / lambda_0)
// the measured rotation rate rises monotonically as friction falls, follows the creep law within
// 6 %, and changes < 5 % with 5 times the solver iterations (the creep is the model's, not
// unconverged friction; measured: 3.8 % below the law at most, 1.7 % with 200 iterations).
TEST(BulletWorld, CreepRateRisesAsFrictionFallsAndIgnoresIterations) {
  const WorldParams d = WorldParams::defaults();
  const double mu_slip = model_slip_mu(0.080, 100.0);
  const double mus[] = {0.42, 0.40, 0.38, 0.36};
  double previous = 0.0;
  for (const double mu : mus) {
    Eigen::Vector2d wrench_error;
    const double rate40 = creep_rate_rad_per_s(mu, 40, &wrench_error);
    const double rate200 = creep_rate_rad_per_s(mu, 200);
    const double lambda = mu_slip / mu;
    const double law =
        d.creep_rate_gain_rad_per_s * (lambda - d.creep_onset_load_ratio) / (1.0 - lambda);
    std::printf(
        "creep mu %.2f (lambda %.3f): %.3f deg/s at 40 it, %.3f deg/s at 200 it (%+.1f %%); law "
        "%.3f deg/s\n",
        mu, lambda, rate40 * 180.0 / robot::kPi, rate200 * 180.0 / robot::kPi,
        100.0 * (rate200 / rate40 - 1.0), law * 180.0 / robot::kPi);
    EXPECT_GT(rate40, 1.2 * previous) << mu;
    EXPECT_LT(std::abs(rate200 / rate40 - 1.0), 0.05) << mu;
    EXPECT_LT(std::abs(rate40 / law - 1.0), 0.06) << mu;
    // the creeping payload's pose shows in the wrench (contact impulses + Newton-Euler)
    std::printf(
        "  wrench vs static analytic of the creeping pose: |f| err %.2e N, |tau| err %.2e "
        "N m\n",
        wrench_error.x(), wrench_error.y());
    EXPECT_LT(wrench_error.x(), 0.06);
    EXPECT_LT(wrench_error.y(), 0.005);
    previous = rate40;
  }
}

// A 10 s transport of the gripped 80 mm off-centre block: speedl legs of 0.3 m/s back and forth
// along base x and y, ramped at 1.5 m/s^2 (an admittance transport's accelerations). Returns the
// payload's rotation in the grasp [rad].
double transport_rotation_rad(double mu) {
  WorldParams p = WorldParams::defaults();
  p.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.50, 0.25);
  p.payload.start = PayloadStart::kInGripper;
  p.payload.com_offset_block_m = Eigen::Vector3d(0.080, 0.0, 0.0);
  p.pad_friction = mu;
  World world(p);
  for (int i = 0; i < 100; ++i) world.step_control();
  const Eigen::Matrix3d R0 = world.truth().payload_truth().T_pads_block.linear();
  const int ticks = static_cast<int>(10.0 / kControlPeriodS);
  for (int i = 0; i < ticks; ++i) {
    const int leg = (i * 2) / 1000 % 4;  // 1 s legs
    Vector6d twist = Vector6d::Zero();
    twist[leg % 2] = leg < 2 ? 0.3 : -0.3;
    if (i % 500 > 400) twist.setZero();  // stop between the points
    world.set_speedl(twist, 1.5);
    world.step_control();
  }
  const Eigen::Matrix3d R1 = world.truth().payload_truth().T_pads_block.linear();
  return Eigen::AngleAxisd(R0.transpose() * R1).angle();
}

// Above the creep onset (mu_slip / lambda_0, plus 15 % for the transport's accelerations) the
// block turns < 0.05 deg in 10 s of transport; at half the gross-slip threshold > 5 deg.
TEST(BulletWorld, TransportAboveThresholdHoldsAndWellBelowSlips) {
  const WorldParams d = WorldParams::defaults();
  const double mu_slip = model_slip_mu(0.080, 100.0);
  const double mu_stick = mu_slip / d.creep_onset_load_ratio;
  const double above = transport_rotation_rad(1.15 * mu_stick);
  const double below = transport_rotation_rad(0.5 * mu_slip);
  std::printf(
      "transport 10 s: mu %.3f (1.15 x creep onset %.3f) turns %.4f deg; mu %.3f (0.5 x "
      "slip %.3f) turns %.2f deg\n",
      1.15 * mu_stick, mu_stick, above * 180.0 / robot::kPi, 0.5 * mu_slip, mu_slip,
      below * 180.0 / robot::kPi);
  EXPECT_LT(above, 0.05 * robot::kPi / 180.0);
  EXPECT_GT(below, 5.0 * robot::kPi / 180.0);
}
#endif

// Placement physics: the block, held at the place height over the bar, is released by opening
// the fingers; after 2 s the physics says whether it rests on the bar. CoM over the bar: it
// balances; CoM 30 mm beyond the bar's edge: it topples.
TEST(BulletWorld, ReleasedBlockBalancesOnlyWithComOverTheBar) {
  for (const bool com_over_bar : {true, false}) {
    WorldParams p = WorldParams::defaults();
    p.payload.start = PayloadStart::kInGripper;
    p.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
    // tool down: block axes = base axes, CoM at TCP x - 85 mm
    const double com_x =
        p.bar_center_xy_base_m.x() + (com_over_bar ? 0.0 : 0.5 * p.bar_width_m + 0.030);
    p.start_tcp_position_base_m =
        Eigen::Vector3d(com_x + 0.085, p.bar_center_xy_base_m.y(),
                        p.bar_top_z_m + 0.5 * p.payload.size_m.z() + 0.001);
    World world(p);
    for (int i = 0; i < 100; ++i) world.step_control();  // grasp
    EXPECT_EQ(world.truth().held_payload(), 0);
    EXPECT_FALSE(world.truth().resting_on_support(0));
    world.set_gripper(false);
    for (int i = 0; i < static_cast<int>(2.0 / kControlPeriodS); ++i) world.step_control();
    const PayloadTruth t = world.truth().payload_truth(0);
    const double tilt_deg =
        std::acos(std::clamp(t.T_base_block.linear()(2, 2), -1.0, 1.0)) * 180.0 / robot::kPi;
    const bool rests = world.truth().resting_on_support(0);
    std::printf("released, CoM %s: tilt %.2f deg after 2 s, resting_on_support %d, held %d\n",
                com_over_bar ? "over the bar" : "30 mm beyond its edge", tilt_deg, rests ? 1 : 0,
                world.truth().held_payload());
    EXPECT_EQ(world.truth().held_payload(), -1);
    EXPECT_EQ(rests, com_over_bar);
    if (com_over_bar) {
      EXPECT_LT(tilt_deg, 1.0);
    } else {
      EXPECT_GT(tilt_deg, 5.0);
    }
  }
}

// More than one payload: add_payload spawns blocks at rest with their own ids and truths; a
// block placed on the bar rests on the support, one on the table does not.
TEST(BulletWorld, AddedPayloadsHaveIdsAndSupportVerdicts) {
  WorldParams p = WorldParams::defaults();
  p.payload.start = PayloadStart::kOnTable;
  p.payload.table_position_base_m = Eigen::Vector3d(0.0, 0.68, 0.0);
  World world(p);
  EXPECT_EQ(world.truth().payload_count(), 1);
  PayloadSpec on_bar;
  on_bar.size_m = Eigen::Vector3d(0.100, 0.040, 0.040);
  on_bar.mass_kg = 0.5;
  on_bar.table_position_base_m =
      Eigen::Vector3d(p.bar_center_xy_base_m.x(), p.bar_center_xy_base_m.y(), 0.0);
  const int id = world.add_payload(on_bar);
  EXPECT_EQ(id, 1);
  EXPECT_EQ(world.truth().payload_count(), 2);
  EXPECT_EQ(world.truth().payload_truth(1).mass_kg, 0.5);
  EXPECT_NEAR(world.truth().payload_truth(1).com_base_m.z(), p.bar_top_z_m + 0.020, 1e-9);
  EXPECT_EQ(world.truth().payload_truth(7).mass_kg, 0.0);
  PayloadSpec bad = on_bar;
  bad.mass_kg = -1.0;
  EXPECT_THROW(world.add_payload(bad), std::invalid_argument);
  for (int i = 0; i < 250; ++i) world.step_control();
  EXPECT_TRUE(world.truth().resting_on_support(1));
  EXPECT_FALSE(world.truth().resting_on_support(0));  // on the table
  EXPECT_FALSE(world.truth().resting_on_support(2));
  EXPECT_EQ(world.truth().held_payload(), -1);
}

// Stacking: a block released onto a block that rests on the bar rests on the support through
// it; released onto a block lying on the table it does not.
TEST(BulletWorld, StackedBlockRestsOnSupportThroughTheBlockBelow) {
  for (const bool on_bar : {true, false}) {
    WorldParams p = WorldParams::defaults();
    const Eigen::Vector2d xy = on_bar ? p.bar_center_xy_base_m : Eigen::Vector2d(0.0, 0.68);
    const double support_z = on_bar ? p.bar_top_z_m : p.table_top_z_m;
    p.payload.start = PayloadStart::kInGripper;  // id 0, held over the lower block
    p.start_tcp_position_base_m =
        Eigen::Vector3d(xy.x(), xy.y(), support_z + 1.5 * p.payload.size_m.z() + 0.001);
    World world(p);
    PayloadSpec lower;  // id 1, centred CoM
    lower.table_position_base_m = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
    ASSERT_EQ(world.add_payload(lower), 1);
    for (int i = 0; i < 100; ++i) world.step_control();
    EXPECT_EQ(world.truth().held_payload(), 0);
    world.set_gripper(false);
    for (int i = 0; i < static_cast<int>(2.0 / kControlPeriodS); ++i) world.step_control();
    const double top_z = world.truth().payload_truth(0).T_base_block.translation().z();
    std::printf("stack on the %s: top block centre %.1f mm above the support, verdicts %d %d\n",
                on_bar ? "bar" : "table", (top_z - support_z) * 1e3,
                world.truth().resting_on_support(0) ? 1 : 0,
                world.truth().resting_on_support(1) ? 1 : 0);
    EXPECT_NEAR(top_z, support_z + 1.5 * p.payload.size_m.z(), 2e-3);
    EXPECT_EQ(world.truth().resting_on_support(1), on_bar);
    EXPECT_EQ(world.truth().resting_on_support(0), on_bar);
  }
}

// Sleep of a resting payload: the block waiting on the table sleeps after 1 s, wakes while the
// closing pads are still clear of it (no contact force yet: the wrench is the gripper's
// alone), and the grasp, the lift and the wrench then are those of a world that never lets it
// sleep; the released block sleeps again where it came to rest.
struct SleepRun {
  bool asleep_before = false;
  double wake_s = -1.0;
  double wrench_error_at_wake_N = 0.0;
  Eigen::Isometry3d T_pads_block = Eigen::Isometry3d::Identity();
  Vector6d held_wrench = Vector6d::Zero();
  bool asleep_after_release = false;
  double rest_height_m = 0.0;  // block centre above the table after the release
};

SleepRun grasp_lift_release(bool sleep) {
  WorldParams p = WorldParams::defaults();
  p.sleep_resting_payloads = sleep;
  p.payload.start = PayloadStart::kOnTable;
  p.payload.com_offset_block_m = Eigen::Vector3d(-0.060, 0.0, 0.0);
  const Eigen::Vector2d xy(0.0, 0.68);
  p.payload.table_position_base_m = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
  const double grasp_z = p.table_top_z_m + 0.5 * p.payload.size_m.z();
  p.start_tcp_position_base_m = Eigen::Vector3d(xy.x(), xy.y(), grasp_z + 0.100);
  World world(p);
  SleepRun r;
  // the first wake: the time and the force error against the gripper alone
  auto run = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / kControlPeriodS)); ++i) {
      const bool was_asleep = world.truth().payload_asleep(0);
      world.step_control();
      if (was_asleep && !world.truth().payload_asleep(0) && r.wake_s < 0.0) {
        r.wake_s = world.time_s();
        r.wrench_error_at_wake_N =
            (world.wrench_sensor() - analytic_static_wrench(world, false)).head<3>().norm();
      }
    }
  };
  run(1.5);
  r.asleep_before = world.truth().payload_asleep(0);
  Vector6d down = Vector6d::Zero();
  down[2] = -0.05;
  world.set_speedl(down, 1.0);
  run(2.0);
  world.set_speedl(Vector6d::Zero(), 1.0);
  run(0.3);
  world.set_gripper(true);
  run(0.8);
  Vector6d up = Vector6d::Zero();
  up[2] = 0.05;
  world.set_speedl(up, 1.0);
  run(0.6);
  world.set_speedl(Vector6d::Zero(), 1.0);
  run(0.3);
  r.T_pads_block = world.truth().payload_truth().T_pads_block;
  r.held_wrench = world.wrench_sensor();
  // back down onto the table and let go
  world.set_speedl(-up, 1.0);
  run(0.6);
  world.set_speedl(Vector6d::Zero(), 1.0);
  run(0.3);
  world.set_gripper(false);
  run(0.5);
  world.set_speedl(up, 1.0);
  run(2.0);
  world.set_speedl(Vector6d::Zero(), 1.0);
  run(1.5);
  r.asleep_after_release = world.truth().payload_asleep(0);
  r.rest_height_m = world.truth().payload_truth().T_base_block.translation().z() - p.table_top_z_m;
  return r;
}

TEST(BulletWorld, RestingPayloadSleepsAndWakesBeforeThePadsTouch) {
  const SleepRun awake = grasp_lift_release(false);
  const SleepRun sleep = grasp_lift_release(true);
  const Eigen::Isometry3d d = awake.T_pads_block.inverse() * sleep.T_pads_block;
  const double shift_m = d.translation().norm();
  const double turn_rad = Eigen::AngleAxisd(d.rotation()).angle();
  const double wrench_diff_N = (sleep.held_wrench - awake.held_wrench).head<3>().norm();
  std::printf(
      "sleep: woke at %.3f s (wrench error %.1e N); held block vs never asleep: %.2e mm, %.2e "
      "deg, wrench %.2e N; after release asleep %d at %.2f mm\n",
      sleep.wake_s, sleep.wrench_error_at_wake_N, shift_m * 1e3, turn_rad * 180.0 / robot::kPi,
      wrench_diff_N, sleep.asleep_after_release ? 1 : 0, sleep.rest_height_m * 1e3);
  EXPECT_FALSE(awake.asleep_before);
  EXPECT_TRUE(sleep.asleep_before);
  EXPECT_GT(sleep.wake_s, 1.5);
  EXPECT_LT(sleep.wrench_error_at_wake_N, 2e-5);  // no pad contact yet
  // measured: 0.23 nm, 6.7e-7 deg, 0 N (both carried rigidly by then; the woken block's
  // contact rows lose their order, not their warm start); bounds about 4x
  EXPECT_LT(shift_m, 1e-9);
  EXPECT_LT(turn_rad, 3e-6 * robot::kPi / 180.0);
  EXPECT_LT(wrench_diff_N, 1e-9);
  EXPECT_TRUE(sleep.asleep_after_release);
  EXPECT_FALSE(awake.asleep_after_release);
  EXPECT_NEAR(sleep.rest_height_m, 0.5 * WorldParams::defaults().payload.size_m.z(), 1e-3);
  EXPECT_NEAR(sleep.rest_height_m, awake.rest_height_m, 1e-4);
}

// Contact-state switching (WorldParams::grasp_stick_switching): the gripped 85 mm off-centre
// block carried in legs of speed_m_s along base axis `axis`, ramped at accel_m_s2, turning the
// direction every 0.5 s, with the rigid carriage and without it.
struct CarriedRun {
  std::vector<Vector6d> wrench;  // per control period
  double turn_rad = 0.0;         // in the pads over the run
  double rigid_share = 0.0;      // of the control periods
  int hand_backs = 0;            // rigid -> contacts
};

CarriedRun carried_transport(bool switching, double mu, int axis, double speed_m_s,
                             double accel_m_s2, double seconds) {
  WorldParams p = WorldParams::defaults();
  p.grasp_stick_switching = switching;
  p.pad_friction = mu;
  p.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.50, 0.25);
  p.payload.start = PayloadStart::kInGripper;
  p.payload.com_offset_block_m = Eigen::Vector3d(-0.085, 0.0, 0.0);
  World world(p);
  for (int i = 0; i < 150; ++i) world.step_control();  // close, settle
  CarriedRun r;
  const Eigen::Matrix3d R0 = world.truth().payload_truth().T_pads_block.linear();
  const int ticks = static_cast<int>(std::lround(seconds / kControlPeriodS));
  int rigid = 0;
  bool was_rigid = world.truth().grasp_rigid();
  for (int i = 0; i < ticks; ++i) {
    Vector6d twist = Vector6d::Zero();
    twist[axis] = (static_cast<int>(i * kControlPeriodS / 0.5) % 2 == 0) ? speed_m_s : -speed_m_s;
    world.set_speedl(twist, accel_m_s2);
    world.step_control();
    r.wrench.push_back(world.wrench_sensor());
    rigid += world.truth().grasp_rigid() ? 1 : 0;
    if (was_rigid && !world.truth().grasp_rigid()) ++r.hand_backs;
    was_rigid = world.truth().grasp_rigid();
  }
  r.rigid_share = static_cast<double>(rigid) / ticks;
  r.turn_rad =
      Eigen::AngleAxisd(R0.transpose() * world.truth().payload_truth().T_pads_block.linear())
          .angle();
  return r;
}

// rms over the runs of the difference of force [N] and torque [N m]
Eigen::Vector2d wrench_rms_difference(const CarriedRun& a, const CarriedRun& b) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < a.wrench.size(); ++i) {
    const Vector6d d = a.wrench[i] - b.wrench[i];
    sum += Eigen::Vector2d(d.head<3>().squaredNorm(), d.tail<3>().squaredNorm());
  }
  return (sum / static_cast<double>(a.wrench.size())).cwiseSqrt();
}

TEST(BulletWorld, StickingGraspCarriedRigidlyGivesTheContactGraspsWrench) {
  // mu 0.8: lambda about 0.45, rigid from the settle on; mu 0.55: about 0.65 at rest, the
  // vertical legs' 4 m/s^2 push it past the creep onset, so the contacts take over and back
  struct Case {
    const char* name;
    double mu;
    int axis;
    double speed, accel;
  };
  for (const Case& c : {Case{"mu 0.8, horizontal", 0.8, 0, 0.2, 2.0},
                        Case{"mu 0.55, vertical", 0.55, 2, 0.15, 4.0}}) {
    const CarriedRun contacts = carried_transport(false, c.mu, c.axis, c.speed, c.accel, 3.0);
    const CarriedRun rigid = carried_transport(true, c.mu, c.axis, c.speed, c.accel, 3.0);
    const Eigen::Vector2d rms = wrench_rms_difference(contacts, rigid);
    std::printf(
        "%s: rigid %.0f %% of the time, %d hand-backs; wrench rms difference %.2e N, %.2e N m; "
        "turn in the pads %.4f deg (contacts only %.4f deg)\n",
        c.name, 100.0 * rigid.rigid_share, rigid.hand_backs, rms.x(), rms.y(),
        rigid.turn_rad * 180.0 / robot::kPi, contacts.turn_rad * 180.0 / robot::kPi);
    EXPECT_EQ(contacts.rigid_share, 0.0);
    // measured: 1.2e-3 N, 2.6e-4 N m at mu 0.8; 2.1e-2 N, 3.9e-3 N m at mu 0.55 (of 10-25 N
    // and 0.8-1.2 N m); bounds about 2.5-3x
    if (c.mu > 0.7) {
      EXPECT_GT(rigid.rigid_share, 0.99);
      EXPECT_LT(rms.x(), 4e-3);
      EXPECT_LT(rms.y(), 1e-3);
      EXPECT_LT(rigid.turn_rad, 1e-3 * robot::kPi / 180.0);
    } else {
      EXPECT_GT(rigid.rigid_share, 0.5);
      EXPECT_LT(rigid.rigid_share, 0.99);
      EXPECT_GE(rigid.hand_backs, 1);
      EXPECT_LT(rms.x(), 0.05);
      EXPECT_LT(rms.y(), 0.01);
      // the creep above the onset happens in the contacts, the same in both (measured 5 %)
      EXPECT_NEAR(rigid.turn_rad / contacts.turn_rad, 1.0, 0.15);
    }
  }
}

// Carried down onto the table at 5 cm/s, the block is handed back to its pad contacts while its
// bounding box is still more than 1 mm above the table (the gap grows with the speed), then
// lands on the table in contacts.
TEST(BulletWorld, RigidGraspHandsBackBeforeThePayloadTouchesAnything) {
  WorldParams p = WorldParams::defaults();
  p.payload.start = PayloadStart::kInGripper;
  p.payload.com_offset_block_m = Eigen::Vector3d(-0.060, 0.0, 0.0);
  const double centre_z = p.table_top_z_m + 0.5 * p.payload.size_m.z();
  p.start_tcp_position_base_m = Eigen::Vector3d(0.0, 0.68, centre_z + 0.030);
  World world(p);
  for (int i = 0; i < 150; ++i) world.step_control();
  ASSERT_TRUE(world.truth().grasp_rigid());
  Vector6d down = Vector6d::Zero();
  down[2] = -0.05;
  world.set_speedl(down, 1.0);
  double last_rigid_gap_m = -1.0;
  bool touched_while_rigid = false;
  for (int i = 0; i < 400; ++i) {  // 0.8 s: 30 mm down and 10 mm into the table's way
    world.step_control();
    const double gap_m = world.truth().payload_truth().T_base_block.translation().z() -
                         0.5 * p.payload.size_m.z() - p.table_top_z_m;
    if (world.truth().grasp_rigid()) {
      last_rigid_gap_m = gap_m;
      touched_while_rigid = touched_while_rigid || gap_m < 0.0;
    }
  }
  const double rest_gap_m = world.truth().payload_truth().T_base_block.translation().z() -
                            0.5 * p.payload.size_m.z() - p.table_top_z_m;
  std::printf("carried down: last rigid step %.2f mm above the table; after 0.8 s %.2f mm\n",
              last_rigid_gap_m * 1e3, rest_gap_m * 1e3);
  EXPECT_FALSE(touched_while_rigid);
  EXPECT_GT(last_rigid_gap_m, 1e-3);
  EXPECT_FALSE(world.truth().grasp_rigid());
  EXPECT_NEAR(rest_gap_m, 0.0, 1e-3);  // on the table: the pads slid on the block
}

// One world per thread: two worlds stepped concurrently give exactly what they give alone (no
// process-wide Bullet state leaks between them).
TEST(BulletWorld, ConcurrentWorldsMatchSequentialRuns) {
  auto run = [](double com_x_m) {
    WorldParams params = WorldParams::defaults();
    params.payload.start = PayloadStart::kInGripper;
    params.payload.com_offset_block_m = Eigen::Vector3d(com_x_m, 0.0, 0.0);
    World world(params);
    Vector6d twist;
    twist << -0.1, 0.1, 0.05, 0.0, 0.0, -0.3;
    for (int i = 0; i < 300; ++i) {
      if (i == 100) world.set_speedl(twist, 2.0);
      world.step_control();
    }
    return world.wrench_sensor();
  };
  const Vector6d alone_a = run(-0.085);
  const Vector6d alone_b = run(0.05);
  Vector6d together_a, together_b;
  std::thread thread_a([&] { together_a = run(-0.085); });
  std::thread thread_b([&] { together_b = run(0.05); });
  thread_a.join();
  thread_b.join();
  EXPECT_TRUE(together_a == alone_a);
  EXPECT_TRUE(together_b == alone_b);
  EXPECT_FALSE(alone_a == alone_b);
}

// The payload's mass distribution: a uniform box plus a point mass that puts the CoM at the
// requested offset; the inertia Bullet integrates with is that body's, about its CoM.
TEST(BulletWorld, PayloadInertiaIsConsistentWithItsMassDistribution) {
  const Eigen::Vector3d offsets[] = {Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d(-0.085, 0.004, 0.006)};
  for (const Eigen::Vector3d& c : offsets) {
    WorldParams params = WorldParams::defaults();
    params.payload.start = PayloadStart::kOnTable;
    params.payload.com_offset_block_m = c;
    params.payload.mass_kg = 1.3;
    const World world(params);
    const PayloadTruth t = world.truth().payload_truth();
    EXPECT_EQ(t.mass_kg, 1.3);
    EXPECT_LT((t.com_offset_block_m - c).norm(), 1e-12);
    EXPECT_LT((t.T_base_block * c - t.com_base_m).norm(), 1e-12);
    const Eigen::Vector3d size = params.payload.size_m;
    const Eigen::Vector3d half = 0.5 * size;
    const double a =
        std::max({std::abs(c.x()) / (0.9 * half.x()), std::abs(c.y()) / (0.9 * half.y()),
                  std::abs(c.z()) / (0.9 * half.z())});
    // about the geometric centre: the box part plus the point mass at c / a
    const double m_box = (1.0 - a) * 1.3;
    Eigen::Matrix3d I_centre = Eigen::Vector3d(size.y() * size.y() + size.z() * size.z(),
                                               size.x() * size.x() + size.z() * size.z(),
                                               size.x() * size.x() + size.y() * size.y())
                                   .asDiagonal() *
                               (m_box / 12.0);
    if (a > 0.0) {
      const Eigen::Vector3d p = c / a;
      I_centre += a * 1.3 * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
    }
    // moved to the CoM (parallel axes)
    const Eigen::Matrix3d I_com =
        I_centre - 1.3 * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    EXPECT_LT((t.inertia_com_block_kg_m2 - I_com).norm(), 1e-12 * (1.0 + I_com.norm()));
  }
}

// A missing or bad field names itself.
TEST(BulletWorld, ParamsValidationNamesTheField) {
  WorldParams params = WorldParams::defaults();
  params.grip_force_N = 200.0;
  try {
    World world(params);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grip_force_N"), std::string::npos) << e.what();
  }
  params = WorldParams::defaults();
  params.physics_dt_s = 0.0015;
  EXPECT_THROW(World{params}, std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Settings, BulletWorldPhysics, ::testing::ValuesIn(kSettings),
                         [](const ::testing::TestParamInfo<Setting>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace wabench::harness

namespace wabench::harness {
namespace {

TEST(PayloadGenerator, SameSeedSameDrawWithinRanges) {
  const PayloadSpec block = WorldParams::defaults().payload;
  const PayloadRanges ranges;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const RandomPayload a = random_payload(seed, block, ranges);
    const RandomPayload b = random_payload(seed, block, ranges);
    ASSERT_EQ(a.payload.mass_kg, b.payload.mass_kg) << "seed " << seed;
    ASSERT_EQ(a.payload.com_offset_block_m, b.payload.com_offset_block_m) << "seed " << seed;
    EXPECT_GE(a.payload.mass_kg, ranges.mass_min_kg);
    EXPECT_LE(a.payload.mass_kg, ranges.mass_max_kg);
    EXPECT_LE(std::abs(a.payload.com_offset_block_m.x()), ranges.com_along_max_m);
    EXPECT_LT(std::abs(a.payload.com_offset_block_m.y()), 0.5 * block.size_m.y());
    EXPECT_LT(std::abs(a.payload.com_offset_block_m.z()), 0.5 * block.size_m.z());
    EXPECT_LE(std::abs(a.payload.grasp_point_m), ranges.grasp_point_max_m);
    EXPECT_GE(a.pad_friction, ranges.friction_min);
    EXPECT_LE(a.pad_friction, ranges.friction_max);
    // Every draw builds a valid world payload.
    WorldParams p = WorldParams::defaults();
    p.payload = a.payload;
    p.pad_friction = a.pad_friction;
    EXPECT_NO_THROW(p.validate()) << "seed " << seed;
  }
  EXPECT_NE(random_payload(1, block).payload.mass_kg, random_payload(2, block).payload.mass_kg);
  PayloadRanges bad;
  bad.com_along_max_m = 0.2;  // beyond the 300 mm block's half length
  EXPECT_THROW(random_payload(1, block, bad), std::invalid_argument);
}

}  // namespace
}  // namespace wabench::harness
