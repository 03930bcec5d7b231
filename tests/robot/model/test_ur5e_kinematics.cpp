// Tests of the UR5e model: FK against the DH table worked by hand, the URDF against the DH FK and
// Universal Robots' published link dynamics, the Jacobian against finite differences of FK, DLS,
// IK round trips, and no allocation.
//
// Random tests are seeded: WABENCH_TEST_SEED overrides the seed, WABENCH_TEST_SCALE multiplies
// the sample counts; every failure message carries the seed.

#include <gtest/gtest.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/SVD>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "robot/model/ur5e_kinematics.hpp"

// ---- allocation counter ------------------------------------------------------------------------
// glibc lets a program interpose malloc; forwarding to __libc_malloc keeps one allocator. Every
// heap allocation (operator new and Eigen's aligned_malloc both end in malloc) is counted while
// g_count_mallocs is set. Not with AddressSanitizer, which owns malloc itself.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define WABENCH_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_count_mallocs{false};
std::atomic<long> g_malloc_calls{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size) noexcept;  // NOLINT: glibc's own malloc
extern "C" void* malloc(std::size_t size) noexcept {
  if (g_count_mallocs.load(std::memory_order_relaxed)) {
    g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  }
  return __libc_malloc(size);
}
#else
#define WABENCH_COUNT_MALLOC 0
#endif

namespace {

using wabench::robot::IkSolutions;
using wabench::robot::kGripper2f140;
using wabench::robot::kNumJoints;
using wabench::robot::kPi;
using wabench::robot::kUr5eDh;
using wabench::robot::kUr5eJointLimits;
using wabench::robot::kUr5eJointNames;
using wabench::robot::Matrix6d;
using wabench::robot::Vector6d;

const std::string kUrdfPath = std::string(WABENCH_URDF_DIR) + "/ur5e_2f140.urdf";

std::uint64_t test_seed() {
  const char* text = std::getenv("WABENCH_TEST_SEED");
  return text != nullptr ? std::stoull(text) : 20240611ULL;
}

int scaled(int count) {
  const char* text = std::getenv("WABENCH_TEST_SCALE");
  const double scale = text != nullptr ? std::stod(text) : 1.0;
  return std::max(1, static_cast<int>(std::lround(scale * count)));
}

std::string seed_note(std::uint64_t seed) {
  return "seed " + std::to_string(seed) + " (rerun with WABENCH_TEST_SEED=" + std::to_string(seed) +
         ")";
}

Vector6d uniform_q(std::mt19937_64& rng, double lo_rad, double hi_rad) {
  std::uniform_real_distribution<double> dist(lo_rad, hi_rad);
  Vector6d q;
  for (Eigen::Index i = 0; i < 6; ++i) {
    q(i) = dist(rng);
  }
  return q;
}

std::string str(const Vector6d& v) {
  Eigen::IOFormat fmt(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", ", ", "", "", "[", "]");
  std::ostringstream out;
  out << v.transpose().format(fmt);
  return out.str();
}

double rotation_error_rad(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(R_a.transpose() * R_b).angle();
}

double d(std::size_t joint) {
  return kUr5eDh[joint].d_m;
}
double a(std::size_t joint) {
  return kUr5eDh[joint].a_m;
}

// Elementary rotations for the hand derivations.
Eigen::Matrix3d rot_x(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// A pose away from the three UR singularities (wrist: sin q5 = 0; elbow: sin q3 = 0; shoulder:
// the wrist centre on the d4 cylinder about base z), so IK branches stay well separated.
bool away_from_singularities(const Vector6d& q_rad) {
  if (std::abs(std::sin(q_rad(4))) < 0.15 || std::abs(std::sin(q_rad(2))) < 0.15) {
    return false;
  }
  const Eigen::Isometry3d T = wabench::robot::forward_kinematics(q_rad);
  const Eigen::Vector3d p_wrist_base = T.translation() - d(5) * T.linear().col(2);
  return std::hypot(p_wrist_base.x(), p_wrist_base.y()) > d(3) + 0.05;
}

// ---- FK by hand ------------------------------------------------------------------------------

TEST(Ur5eForwardKinematics, ZeroPoseMatchesDhByHand) {
  const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(Vector6d::Zero());
  // Arm stretched along -x base (a2, a3 < 0), d4 and d6 along -y, d5 down.
  const Eigen::Vector3d p_expected_base(a(1) + a(2), -(d(3) + d(5)), d(0) - d(4));
  EXPECT_NEAR((T_base_flange.translation() - p_expected_base).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T_base_flange.translation() - Eigen::Vector3d(-0.8172, -0.2329, 0.0628)).norm(), 0.0,
              1e-12);
  // R = Rx(pi/2) Rx(pi/2) Rx(-pi/2): the flange z points along -y base.
  EXPECT_LT(rotation_error_rad(T_base_flange.linear(), rot_x(kPi / 2.0)), 1e-12);
}

TEST(Ur5eForwardKinematics, UprightPoseMatchesDhByHand) {
  Vector6d q;
  q << 0.0, -kPi / 2.0, 0.0, -kPi / 2.0, 0.0, 0.0;
  const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(q);
  // Upper arm and forearm straight up, the wrist 1 bend turns d5 up as well.
  const Eigen::Vector3d p_expected_base(0.0, -(d(3) + d(5)), d(0) - a(1) - a(2) + d(4));
  EXPECT_NEAR((T_base_flange.translation() - p_expected_base).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T_base_flange.translation() - Eigen::Vector3d(0.0, -0.2329, 1.0794)).norm(), 0.0,
              1e-12);
  EXPECT_LT(rotation_error_rad(T_base_flange.linear(), rot_x(kPi / 2.0) * rot_z(kPi)), 1e-12);
}

TEST(Ur5eForwardKinematics, ShoulderPanTurnsTheZeroPoseAboutBaseZ) {
  Vector6d q = Vector6d::Zero();
  q(0) = kPi / 2.0;
  const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(q);
  EXPECT_NEAR((T_base_flange.translation() - Eigen::Vector3d(0.2329, -0.8172, 0.0628)).norm(), 0.0,
              1e-12);
  EXPECT_LT(rotation_error_rad(T_base_flange.linear(), rot_z(kPi / 2.0) * rot_x(kPi / 2.0)), 1e-12);
}

TEST(Ur5eForwardKinematics, JointFramesChainToTheFlangeAndTcpVariantAppliesTheOffset) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int n = 0; n < scaled(50); ++n) {
    const Vector6d q = uniform_q(rng, -2.0 * kPi, 2.0 * kPi);
    SCOPED_TRACE("q = " + str(q));
    const auto frames = wabench::robot::joint_frames(q);
    const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(q);
    EXPECT_TRUE(frames[0].isApprox(Eigen::Isometry3d::Identity(), 1e-15));
    EXPECT_LT((frames[kNumJoints].matrix() - T_base_flange.matrix()).cwiseAbs().maxCoeff(), 1e-12);

    Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
    T_flange_tcp.translation() = Eigen::Vector3d(0.01, -0.02, 0.2);
    T_flange_tcp.linear() = rot_z(0.3) * rot_x(-0.2);
    const Eigen::Isometry3d T_base_tcp = wabench::robot::forward_kinematics(q, T_flange_tcp);
    EXPECT_LT(((T_base_flange * T_flange_tcp).matrix() - T_base_tcp.matrix()).cwiseAbs().maxCoeff(),
              1e-12);
  }
  const Eigen::Isometry3d T_flange_tcp = wabench::robot::gripper_flange_to_tcp();
  EXPECT_TRUE(T_flange_tcp.linear().isIdentity());
  EXPECT_EQ(T_flange_tcp.translation(), Eigen::Vector3d(0.0, 0.0, kGripper2f140.tcp_z_m));
}

TEST(Ur5eForwardKinematics, BadArgumentsThrowInvalidArgument) {
  Vector6d q_bad = Vector6d::Zero();
  q_bad(3) = std::numeric_limits<double>::quiet_NaN();
  Eigen::Isometry3d T_bad = Eigen::Isometry3d::Identity();
  T_bad.translation().x() = std::numeric_limits<double>::infinity();
  const Eigen::Isometry3d T_ok = wabench::robot::forward_kinematics(Vector6d::Zero());

  EXPECT_THROW(wabench::robot::forward_kinematics(q_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::forward_kinematics(Vector6d::Zero(), T_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::joint_frames(q_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::geometric_jacobian(q_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::geometric_jacobian(Vector6d::Zero(), T_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::inverse_kinematics(T_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::inverse_kinematics(T_ok, T_bad), std::invalid_argument);
  EXPECT_THROW(wabench::robot::closest_solution(IkSolutions{}, q_bad), std::invalid_argument);
  Vector6d q_outside = Vector6d::Zero();
  q_outside(0) = 7.0;  // > 2 pi
  EXPECT_THROW(wabench::robot::closest_solution(IkSolutions{}, q_outside), std::invalid_argument);

  const Matrix6d J = wabench::robot::geometric_jacobian(Vector6d::Constant(0.5));
  EXPECT_THROW(wabench::robot::damped_least_squares(J, Vector6d::Ones(), -0.1),
               std::invalid_argument);
  EXPECT_THROW(wabench::robot::damped_least_squares(J, q_bad, 0.1), std::invalid_argument);
  try {
    wabench::robot::forward_kinematics(q_bad);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q_rad"), std::string::npos) << e.what();
  }
}

// ---- URDF cross-check --------------------------------------------------------------------------

class Ur5eUrdf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = urdf::parseURDFFile(kUrdfPath); }
  static void TearDownTestSuite() { model_.reset(); }

  void SetUp() override { ASSERT_NE(model_, nullptr) << "could not parse " << kUrdfPath; }

  static Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
            .toRotationMatrix();
    T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
    return T;
  }

  static Eigen::Vector3d to_vector(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

  // Parent-link-to-child-link transform of a joint at its position (mimic joints follow theirs).
  static Eigen::Isometry3d joint_motion(const urdf::Joint& joint,
                                        const std::map<std::string, double>& q) {
    double value = 0.0;
    if (joint.mimic) {
      const auto it = q.find(joint.mimic->joint_name);
      value = joint.mimic->offset + joint.mimic->multiplier * (it != q.end() ? it->second : 0.0);
    } else if (const auto it = q.find(joint.name); it != q.end()) {
      value = it->second;
    }
    Eigen::Isometry3d T = to_isometry(joint.parent_to_joint_origin_transform);
    const Eigen::Vector3d axis = to_vector(joint.axis);
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      T.rotate(Eigen::AngleAxisd(value, axis));
    } else if (joint.type == urdf::Joint::PRISMATIC) {
      T.translate(value * axis);
    }
    return T;
  }

  // T_root_link (root = base_link), walking from the link up to the root.
  static Eigen::Isometry3d pose_in_root(const std::string& link_name,
                                        const std::map<std::string, double>& q) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    urdf::LinkConstSharedPtr link = model_->getLink(link_name);
    if (!link) {
      throw std::runtime_error("no link " + link_name);
    }
    while (link->parent_joint) {
      T = joint_motion(*link->parent_joint, q) * T;
      link = link->getParent();
    }
    return T;
  }

  static Eigen::Isometry3d pose_between(const std::string& a_link, const std::string& b_link,
                                        const std::map<std::string, double>& q) {
    return pose_in_root(a_link, q).inverse() * pose_in_root(b_link, q);
  }

  static std::map<std::string, double> arm_positions(const Vector6d& q_rad) {
    std::map<std::string, double> q;
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      q[std::string(kUr5eJointNames[i])] = q_rad(static_cast<Eigen::Index>(i));
    }
    return q;
  }

  static urdf::ModelInterfaceSharedPtr model_;
};

urdf::ModelInterfaceSharedPtr Ur5eUrdf::model_;

TEST_F(Ur5eUrdf, ChainFromBaseToTool0MatchesDhForwardKinematics) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  double worst_position_m = 0.0;
  double worst_rotation_rad = 0.0;
  for (int n = 0; n < scaled(200); ++n) {
    const Vector6d q = uniform_q(rng, -2.0 * kPi, 2.0 * kPi);
    SCOPED_TRACE("q = " + str(q));
    const auto positions = arm_positions(q);
    const Eigen::Isometry3d T_base_tool0 = pose_between("base", "tool0", positions);
    const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(q);
    const double position_error_m =
        (T_base_tool0.translation() - T_base_flange.translation()).norm();
    const double rotation_error = rotation_error_rad(T_base_tool0.linear(), T_base_flange.linear());
    EXPECT_LT(position_error_m, 1e-9);
    EXPECT_LT(rotation_error, 1e-9);
    worst_position_m = std::max(worst_position_m, position_error_m);
    worst_rotation_rad = std::max(worst_rotation_rad, rotation_error);

    // Each URDF joint turns about the z axis of DH frame i, through a point on that axis.
    const auto frames = wabench::robot::joint_frames(q);
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      const urdf::JointConstSharedPtr joint = model_->getJoint(std::string(kUr5eJointNames[i]));
      ASSERT_TRUE(joint);
      const Eigen::Isometry3d T_base_joint =
          pose_between("base", joint->parent_link_name, positions) *
          to_isometry(joint->parent_to_joint_origin_transform);
      const Eigen::Vector3d axis_base = T_base_joint.linear() * to_vector(joint->axis);
      const Eigen::Vector3d z_dh_base = frames[i].linear().col(2);
      EXPECT_LT((axis_base - z_dh_base).norm(), 1e-9) << kUr5eJointNames[i];
      const Eigen::Vector3d offset_base = T_base_joint.translation() - frames[i].translation();
      EXPECT_LT(offset_base.cross(z_dh_base).norm(), 1e-9) << kUr5eJointNames[i];
    }
  }
  RecordProperty("worst_position_error_m", std::to_string(worst_position_m));
  RecordProperty("worst_rotation_error_rad", std::to_string(worst_rotation_rad));
}

TEST_F(Ur5eUrdf, BaseIsBaseLinkTurnedByPiAndFlangeFramesCoincide) {
  const std::map<std::string, double> zero;
  const Eigen::Isometry3d T_base_link_base = pose_between("base_link", "base", zero);
  EXPECT_LT(rotation_error_rad(T_base_link_base.linear(), rot_z(kPi)), 1e-15);
  EXPECT_LT(T_base_link_base.translation().norm(), 1e-15);
  // The controller's base is the frame the arm chain hangs from.
  EXPECT_TRUE(
      pose_between("base", "base_link_inertia", zero).isApprox(Eigen::Isometry3d::Identity()));
  // UR5e: the F/T sensor frame is the flange frame; wrist_3_link also coincides with tool0.
  EXPECT_TRUE(pose_between("tool0", "ft_sensor", zero).isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_LT((pose_between("wrist_3_link", "tool0", zero).matrix() - Eigen::Matrix4d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
  // TCP: a pure offset along tool0 z, as kGripper2f140 says.
  const Eigen::Isometry3d T_tool0_tcp = pose_between("tool0", "tcp", zero);
  EXPECT_LT((T_tool0_tcp.matrix() - wabench::robot::gripper_flange_to_tcp().matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

struct LinkInertial {
  const char* link;
  double mass_kg;
  Eigen::Vector3d com_m;
  Eigen::Vector3d rpy_rad;
  double ixx, iyy, izz;  // [kg m^2], in the inertial frame
};

TEST_F(Ur5eUrdf, ArmLinkInertialsMatchTheReference) {
  // Universal Robots' published UR5e link dynamics (mass, CoM, inertia per link).
  const std::vector<LinkInertial> expected{
      {"shoulder_link",
       3.761,
       {0, -0.00193, -0.02561},
       {kPi / 2, 0, 0},
       0.0070021,
       0.0064809,
       0.0065729},
      {"upper_arm_link", 8.058, {-0.2125, 0, 0.11336}, {0, 0, 0}, 0.0150589, 0.3338809, 0.3324721},
      {"forearm_link", 2.846, {-0.2422, 0, 0.0265}, {0, 0, 0}, 0.0039963, 0.0787925, 0.0784851},
      {"wrist_1_link",
       1.37,
       {0, -0.01634, -0.0018},
       {kPi / 2, 0, 0},
       0.0016549,
       0.0013596,
       0.0012628},
      {"wrist_2_link",
       1.3,
       {0, 0.01634, -0.0018},
       {-kPi / 2, 0, 0},
       0.0013562,
       0.0012783,
       0.0009661},
      {"wrist_3_link", 0.365, {0, 0, -0.001159}, {0, 0, 0}, 0.00018694, 0.00018908, 0.00025756},
  };
  for (const auto& e : expected) {
    SCOPED_TRACE(e.link);
    const urdf::LinkConstSharedPtr link = model_->getLink(e.link);
    ASSERT_TRUE(link);
    ASSERT_TRUE(link->inertial);
    const urdf::Inertial& in = *link->inertial;
    EXPECT_DOUBLE_EQ(in.mass, e.mass_kg);
    EXPECT_LT((to_vector(in.origin.position) - e.com_m).norm(), 1e-15);
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    in.origin.rotation.getRPY(roll, pitch, yaw);
    EXPECT_LT((Eigen::Vector3d(roll, pitch, yaw) - e.rpy_rad).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(in.ixx, e.ixx);
    EXPECT_DOUBLE_EQ(in.iyy, e.iyy);
    EXPECT_DOUBLE_EQ(in.izz, e.izz);
    // Off-diagonals are small (the published largest is the forearm's ixz, 1.37e-3 kg m^2).
    EXPECT_LE(std::max({std::abs(in.ixy), std::abs(in.ixz), std::abs(in.iyz)}), 1.373e-3);
  }
  // The off-diagonals come from UR's physical_parameters.yaml; spot-check the largest.
  EXPECT_DOUBLE_EQ(model_->getLink("forearm_link")->inertial->ixz, 0.00137272);
  const urdf::LinkConstSharedPtr base = model_->getLink("base_link_inertia");
  ASSERT_TRUE(base && base->inertial);
  EXPECT_DOUBLE_EQ(base->inertial->mass, 4.0);
}

TEST_F(Ur5eUrdf, ArmJointLimitsMatchTheConstants) {
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    SCOPED_TRACE(std::string(kUr5eJointNames[i]));
    const urdf::JointConstSharedPtr joint = model_->getJoint(std::string(kUr5eJointNames[i]));
    ASSERT_TRUE(joint && joint->limits);
    EXPECT_EQ(joint->type, urdf::Joint::REVOLUTE);
    EXPECT_NEAR(joint->limits->lower, kUr5eJointLimits.position_min_rad[i], 1e-15);
    EXPECT_NEAR(joint->limits->upper, kUr5eJointLimits.position_max_rad[i], 1e-15);
    EXPECT_NEAR(joint->limits->velocity, kUr5eJointLimits.velocity_max_rad_s[i], 1e-15);
    EXPECT_DOUBLE_EQ(joint->limits->effort, kUr5eJointLimits.torque_max_Nm[i]);
  }
  EXPECT_DOUBLE_EQ(kUr5eJointLimits.velocity_max_rad_s[0], 180.0 * kPi / 180.0);
}

TEST_F(Ur5eUrdf, GripperHasTwoMimickedPrismaticPadsWithA140mmStroke) {
  const urdf::JointConstSharedPtr left = model_->getJoint("left_pad_joint");
  const urdf::JointConstSharedPtr right = model_->getJoint("right_pad_joint");
  ASSERT_TRUE(left && right && left->limits && right->limits);
  EXPECT_EQ(left->type, urdf::Joint::PRISMATIC);
  EXPECT_EQ(right->type, urdf::Joint::PRISMATIC);
  EXPECT_EQ(left->child_link_name, "left_pad");
  EXPECT_EQ(right->child_link_name, "right_pad");
  EXPECT_EQ(left->parent_link_name, "gripper_base");
  EXPECT_EQ(right->parent_link_name, "gripper_base");
  EXPECT_FALSE(left->mimic);
  ASSERT_TRUE(right->mimic);
  EXPECT_EQ(right->mimic->joint_name, "left_pad_joint");
  EXPECT_DOUBLE_EQ(right->mimic->multiplier, 1.0);
  EXPECT_DOUBLE_EQ(right->mimic->offset, 0.0);
  EXPECT_DOUBLE_EQ(left->limits->upper - left->limits->lower, kGripper2f140.pad_travel_m);
  EXPECT_DOUBLE_EQ(right->limits->upper - right->limits->lower, kGripper2f140.pad_travel_m);
  EXPECT_NEAR(
      left->limits->upper - left->limits->lower + right->limits->upper - right->limits->lower,
      0.140, 1e-15);

  // Pads close along gripper y: inner faces 140 mm apart open, touching closed, centred on the
  // TCP throughout.
  const auto inner_gap_m = [&](double travel_m) {
    const std::map<std::string, double> q{{"left_pad_joint", travel_m}};
    const Eigen::Isometry3d T_tcp_left = pose_between("tcp", "left_pad", q);
    const Eigen::Isometry3d T_tcp_right = pose_between("tcp", "right_pad", q);
    const auto& left_box =
        dynamic_cast<const urdf::Box&>(*model_->getLink("left_pad")->collision->geometry);
    const auto& right_box =
        dynamic_cast<const urdf::Box&>(*model_->getLink("right_pad")->collision->geometry);
    EXPECT_NEAR(T_tcp_left.translation().x(), 0.0, 1e-15);
    EXPECT_NEAR(T_tcp_left.translation().z(), 0.0, 1e-15);
    EXPECT_NEAR(T_tcp_left.translation().y(), -T_tcp_right.translation().y(), 1e-15);
    return (T_tcp_left.translation().y() - left_box.dim.y / 2.0) -
           (T_tcp_right.translation().y() + right_box.dim.y / 2.0);
  };
  EXPECT_NEAR(inner_gap_m(0.0), kGripper2f140.stroke_m, 1e-12);
  EXPECT_NEAR(inner_gap_m(kGripper2f140.pad_travel_m), 0.0, 1e-12);

  for (const char* pad : {"left_pad", "right_pad"}) {
    SCOPED_TRACE(pad);
    const urdf::LinkConstSharedPtr link = model_->getLink(pad);
    ASSERT_TRUE(link && link->inertial && link->collision);
    EXPECT_DOUBLE_EQ(link->inertial->mass, kGripper2f140.pad_mass_kg);
    const auto& box = dynamic_cast<const urdf::Box&>(*link->collision->geometry);
    EXPECT_NEAR(box.dim.x, 0.022, 1e-15);  // pad width
    EXPECT_NEAR(box.dim.y, 0.008, 1e-15);  // thickness, along the closing axis
    EXPECT_NEAR(box.dim.z, 0.038, 1e-15);  // length along the finger
  }
  const urdf::LinkConstSharedPtr body = model_->getLink("gripper_base");
  ASSERT_TRUE(body && body->inertial);
  EXPECT_DOUBLE_EQ(body->inertial->mass, kGripper2f140.body_mass_kg);
  const Eigen::Isometry3d T_tool0_body = pose_between("tool0", "gripper_base", {});
  const Eigen::Vector3d p_com_tool0 = T_tool0_body * to_vector(body->inertial->origin.position);
  EXPECT_LT((p_com_tool0 - Eigen::Vector3d(0.0, 0.0, kGripper2f140.body_com_z_m)).norm(), 1e-15);
}

TEST_F(Ur5eUrdf, EveryMassiveLinkHasOneBoxCollisionEqualToItsVisual) {
  std::vector<urdf::LinkSharedPtr> links;
  model_->getLinks(links);
  int massive = 0;
  for (const auto& link : links) {
    SCOPED_TRACE(link->name);
    if (!link->inertial) {
      // Frame-only links carry nothing a physics engine could collide with.
      EXPECT_FALSE(link->collision);
      EXPECT_FALSE(link->visual);
      continue;
    }
    ++massive;
    EXPECT_GT(link->inertial->mass, 0.0);
    ASSERT_TRUE(link->collision && link->visual);
    EXPECT_EQ(link->collision_array.size(), 1U);
    ASSERT_EQ(link->collision->geometry->type, urdf::Geometry::BOX);
    ASSERT_EQ(link->visual->geometry->type, urdf::Geometry::BOX);
    const auto& c = dynamic_cast<const urdf::Box&>(*link->collision->geometry);
    const auto& v = dynamic_cast<const urdf::Box&>(*link->visual->geometry);
    EXPECT_EQ(to_vector(c.dim), to_vector(v.dim));
    EXPECT_TRUE(
        to_isometry(link->collision->origin).isApprox(to_isometry(link->visual->origin), 1e-15));
  }
  // base, shoulder, upper arm, forearm, 3 wrists, gripper body, 2 pads.
  EXPECT_EQ(massive, 10);
}

// ---- Jacobian ----------------------------------------------------------------------------------

// Central differences: v = dp/dq, omega from log(R(q+h) R(q-h)^T) / 2h; both O(h^2).
Matrix6d finite_difference_jacobian(const Vector6d& q, const Eigen::Isometry3d& T_flange_point) {
  constexpr double kStepRad = 1e-6;
  Matrix6d J;
  for (Eigen::Index i = 0; i < 6; ++i) {
    Vector6d q_plus = q;
    Vector6d q_minus = q;
    q_plus(i) += kStepRad;
    q_minus(i) -= kStepRad;
    const Eigen::Isometry3d T_plus = wabench::robot::forward_kinematics(q_plus, T_flange_point);
    const Eigen::Isometry3d T_minus = wabench::robot::forward_kinematics(q_minus, T_flange_point);
    J.block<3, 1>(0, i) = (T_plus.translation() - T_minus.translation()) / (2.0 * kStepRad);
    const Eigen::AngleAxisd delta(T_plus.linear() * T_minus.linear().transpose());
    J.block<3, 1>(3, i) = delta.axis() * delta.angle() / (2.0 * kStepRad);
  }
  return J;
}

TEST(Ur5eJacobian, MatchesCentralDifferencesOfForwardKinematics) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset_m(-0.1, 0.25);
  for (int n = 0; n < scaled(100); ++n) {
    const Vector6d q = uniform_q(rng, -2.0 * kPi, 2.0 * kPi);
    SCOPED_TRACE("q = " + str(q));
    const Matrix6d J_flange = wabench::robot::geometric_jacobian(q);
    const Matrix6d J_flange_fd = finite_difference_jacobian(q, Eigen::Isometry3d::Identity());
    EXPECT_LT((J_flange.topRows<3>() - J_flange_fd.topRows<3>()).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((J_flange.bottomRows<3>() - J_flange_fd.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-8);

    Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
    T_flange_tcp.translation() = Eigen::Vector3d(offset_m(rng), offset_m(rng), offset_m(rng));
    T_flange_tcp.linear() = rot_z(offset_m(rng)) * rot_x(offset_m(rng));
    const Matrix6d J_tcp = wabench::robot::geometric_jacobian(q, T_flange_tcp);
    const Matrix6d J_tcp_fd = finite_difference_jacobian(q, T_flange_tcp);
    EXPECT_LT((J_tcp.topRows<3>() - J_tcp_fd.topRows<3>()).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((J_tcp.bottomRows<3>() - J_tcp_fd.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// ---- damped least squares ----------------------------------------------------------------------

TEST(Ur5eDampedLeastSquares, ReproducesTheTwistAwayFromSingularities) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  int tried = 0;
  for (int n = 0; n < scaled(100); ++n) {
    const Vector6d q = uniform_q(rng, -kPi, kPi);
    const Matrix6d J =
        wabench::robot::geometric_jacobian(q, wabench::robot::gripper_flange_to_tcp());
    const double sigma_min = Eigen::JacobiSVD<Matrix6d>(J).singularValues()(5);
    if (sigma_min < 0.05) {
      continue;
    }
    ++tried;
    SCOPED_TRACE("q = " + str(q));
    Vector6d twist;
    for (Eigen::Index i = 0; i < 6; ++i) {
      twist(i) = 0.2 * normal(rng);
    }
    const Vector6d qd = wabench::robot::damped_least_squares(J, twist, 1e-3);
    // Residual of DLS is lambda^2 / (sigma^2 + lambda^2) per singular direction.
    EXPECT_LT((J * qd - twist).norm(), 1e-3 * twist.norm());
    const Vector6d qd_exact = wabench::robot::damped_least_squares(J, twist, 0.0);
    EXPECT_LT((J * qd_exact - twist).norm(), 1e-10 * twist.norm());
    EXPECT_LT((qd_exact - J.partialPivLu().solve(twist)).norm(), 1e-9 * (1.0 + qd_exact.norm()));
  }
  EXPECT_GT(tried, scaled(100) / 4) << "too few non-singular samples";
}

TEST(Ur5eDampedLeastSquares, StaysBoundedAtASingularity) {
  // q = 0: wrist (q5 = 0) and elbow (q3 = 0) singular at once.
  const Matrix6d J = wabench::robot::geometric_jacobian(Vector6d::Zero());
  EXPECT_LT(Eigen::JacobiSVD<Matrix6d>(J).singularValues()(5), 1e-12);
  const Vector6d twist = (Vector6d() << 0.1, -0.2, 0.05, 0.3, 0.1, -0.2).finished();
  for (const double damping_lambda : {1e-3, 1e-2, 0.1}) {
    const Vector6d qd = wabench::robot::damped_least_squares(J, twist, damping_lambda);
    EXPECT_TRUE(qd.allFinite());
    EXPECT_LE(qd.norm(), twist.norm() / (2.0 * damping_lambda) * (1.0 + 1e-9));
  }
}

// ---- inverse kinematics ------------------------------------------------------------------------

TEST(Ur5eInverseKinematics, EverySolutionReproducesTheGeneratingPose) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise_rad(-1e-3, 1e-3);
  int tested = 0;
  for (int n = 0; n < scaled(400); ++n) {
    const Vector6d q = uniform_q(rng, -2.0 * kPi + 0.01, 2.0 * kPi - 0.01);
    if (!away_from_singularities(q)) {
      continue;
    }
    ++tested;
    SCOPED_TRACE("q = " + str(q));
    const Eigen::Isometry3d T_base_flange = wabench::robot::forward_kinematics(q);
    const IkSolutions solutions = wabench::robot::inverse_kinematics(T_base_flange);
    ASSERT_GE(solutions.count, 1U);
    ASSERT_LE(solutions.count, IkSolutions::kMaxSolutions);
    for (std::size_t k = 0; k < solutions.count; ++k) {
      const Vector6d& q_k = solutions.q_rad[k];
      SCOPED_TRACE("solution " + str(q_k));
      ASSERT_TRUE(q_k.allFinite());
      EXPECT_TRUE((q_k.array() >= -kPi).all() && (q_k.array() < kPi).all());
      const Eigen::Isometry3d T_k = wabench::robot::forward_kinematics(q_k);
      EXPECT_LT((T_k.translation() - T_base_flange.translation()).norm(), 1e-9);
      EXPECT_LT(rotation_error_rad(T_k.linear(), T_base_flange.linear()), 1e-9);
      for (std::size_t j = 0; j < k; ++j) {
        EXPECT_GT((solutions.q_rad[j] - q_k).cwiseAbs().maxCoeff(), 1e-9) << "duplicate";
      }
    }
    Vector6d q_seed = q;
    for (Eigen::Index i = 0; i < 6; ++i) {
      q_seed(i) += noise_rad(rng);
    }
    const auto q_closest = wabench::robot::closest_solution(solutions, q_seed);
    ASSERT_TRUE(q_closest.has_value());
    EXPECT_LT((*q_closest - q).cwiseAbs().maxCoeff(), 1e-9) << "closest " << str(*q_closest);
  }
  EXPECT_GT(tested, scaled(400) / 4) << "too few non-singular samples";
}

TEST(Ur5eInverseKinematics, TcpVariantSolvesForTheFlange) {
  const std::uint64_t seed = test_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d T_flange_tcp = wabench::robot::gripper_flange_to_tcp();
  for (int n = 0; n < scaled(100); ++n) {
    const Vector6d q = uniform_q(rng, -kPi, kPi);
    if (!away_from_singularities(q)) {
      continue;
    }
    SCOPED_TRACE("q = " + str(q));
    const Eigen::Isometry3d T_base_tcp = wabench::robot::forward_kinematics(q, T_flange_tcp);
    const IkSolutions solutions = wabench::robot::inverse_kinematics(T_base_tcp, T_flange_tcp);
    ASSERT_GE(solutions.count, 1U);
    const auto q_closest = wabench::robot::closest_solution(solutions, q);
    ASSERT_TRUE(q_closest.has_value());
    EXPECT_LT((*q_closest - q).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Ur5eInverseKinematics, SingularPosesAreSolvedAndUnreachableOnesGiveNone) {
  // q = 0 is wrist and elbow singular: q6 comes from the hint, q4 absorbs the rest.
  const Eigen::Isometry3d T_zero = wabench::robot::forward_kinematics(Vector6d::Zero());
  const IkSolutions at_zero = wabench::robot::inverse_kinematics(T_zero, 0.4);
  ASSERT_GE(at_zero.count, 1U);
  for (std::size_t k = 0; k < at_zero.count; ++k) {
    const Eigen::Isometry3d T_k = wabench::robot::forward_kinematics(at_zero.q_rad[k]);
    EXPECT_LT((T_k.translation() - T_zero.translation()).norm(), 1e-6);
    EXPECT_LT(rotation_error_rad(T_k.linear(), T_zero.linear()), 1e-6);
  }

  Eigen::Isometry3d T_far = Eigen::Isometry3d::Identity();
  T_far.translation() = Eigen::Vector3d(1.2, 0.3, 0.2);  // beyond the 850 mm reach
  EXPECT_EQ(wabench::robot::inverse_kinematics(T_far).count, 0U);
  Eigen::Isometry3d T_on_axis = Eigen::Isometry3d::Identity();
  T_on_axis.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);  // wrist centre inside the d4 cylinder
  EXPECT_EQ(wabench::robot::inverse_kinematics(T_on_axis).count, 0U);
  EXPECT_FALSE(wabench::robot::closest_solution(IkSolutions{}, Vector6d::Zero()).has_value());
}

TEST(Ur5eInverseKinematics, PaperWaypointsAreReachableWithTheGripperPointingDown) {
  // The paper's waypoints (TCP in base [m]); tool z pointing down (-z base).
  const std::vector<Eigen::Vector3d> waypoints{
      {-0.10, 0.350, 0.300}, {0.000, 0.685, 0.050}, {0.000, 0.680, -0.013}, {0.133, 0.492, 0.2446},
      {-0.30, 0.300, 0.030}, {-0.30, 0.300, 0.020}, {0.000, 0.400, 0.300}};
  const Eigen::Isometry3d T_flange_tcp = wabench::robot::gripper_flange_to_tcp();
  for (const auto& p_tcp_base : waypoints) {
    SCOPED_TRACE(::testing::Message() << "p_tcp_base = " << p_tcp_base.transpose());
    Eigen::Isometry3d T_base_tcp = Eigen::Isometry3d::Identity();
    T_base_tcp.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    T_base_tcp.translation() = p_tcp_base;
    const IkSolutions solutions = wabench::robot::inverse_kinematics(T_base_tcp, T_flange_tcp);
    EXPECT_GE(solutions.count, 1U);
    for (std::size_t k = 0; k < solutions.count; ++k) {
      const Eigen::Isometry3d T_k =
          wabench::robot::forward_kinematics(solutions.q_rad[k], T_flange_tcp);
      EXPECT_LT((T_k.translation() - p_tcp_base).norm(), 1e-9);
    }
  }
}

// ---- real-time property ------------------------------------------------------------------------

TEST(Ur5eRealTime, ForwardKinematicsJacobianAndDlsDoNotAllocate) {
#if WABENCH_COUNT_MALLOC
  Vector6d q;
  q << 0.3, -1.2, 1.4, -1.7, -1.5, 0.2;
  const Eigen::Isometry3d T_flange_tcp = wabench::robot::gripper_flange_to_tcp();
  const Vector6d twist = Vector6d::Constant(0.05);
  double sink = 0.0;

  // The counter must see allocations at all, or a zero below would prove nothing.
  g_malloc_calls = 0;
  g_count_mallocs = true;
  std::vector<double>* probe = new std::vector<double>(16, 1.0);
  g_count_mallocs = false;
  delete probe;
  ASSERT_GE(g_malloc_calls.load(), 2) << "malloc interposition is not active";

  g_malloc_calls = 0;
  g_count_mallocs = true;
  for (int n = 0; n < 100; ++n) {
    const Eigen::Isometry3d T_base_tcp = wabench::robot::forward_kinematics(q, T_flange_tcp);
    const auto frames = wabench::robot::joint_frames(q);
    const Matrix6d J = wabench::robot::geometric_jacobian(q, T_flange_tcp);
    const Vector6d qd = wabench::robot::damped_least_squares(J, twist, 0.01);
    const IkSolutions solutions = wabench::robot::inverse_kinematics(T_base_tcp, T_flange_tcp);
    const auto q_closest = wabench::robot::closest_solution(solutions, q);
    sink += T_base_tcp.translation().x() + frames[3].translation().y() + qd(0) +
            (q_closest ? (*q_closest)(1) : 0.0);
  }
  g_count_mallocs = false;
  EXPECT_EQ(g_malloc_calls.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
#else
  GTEST_SKIP() << "malloc interposition needs glibc and no AddressSanitizer";
#endif
}

}  // namespace
