#include "robot/model/ur5e_kinematics.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "controller/number_text.hpp"

namespace wabench::robot {
namespace {

// A solution counts only if FK reproduces the target this well; this rejects the spurious
// branches that clamping acos arguments at the edge of the workspace lets through.
constexpr double kIkPositionTolMeters = 1e-6;
constexpr double kIkRotationTolRad = 1e-6;
// Below this |sin q5| the wrist is singular and q6 cannot be recovered from the orientation.
constexpr double kWristSingularSin = 1e-10;
// acos/asin arguments this far beyond +-1 are rounding, not an unreachable pose.
constexpr double kUnitSlack = 1e-12;

constexpr DhRow dh(std::size_t joint) {
  return kUr5eDh[joint];
}

template <typename Derived>
std::string format_values(const Eigen::DenseBase<Derived>& values) {
  std::ostringstream out;
  out << '[';
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    out << (i > 0 ? ", " : "") << controller::number_text(values(i));
  }
  out << ']';
  return out.str();
}

// Errors at the edge only: building the message allocates, the finite path never gets here.
template <typename Derived>
void require_finite(const Eigen::DenseBase<Derived>& values, const char* function,
                    const char* field) {
  if (!values.derived().allFinite()) {
    throw std::invalid_argument(std::string(function) + ": " + field + " must be finite, got " +
                                format_values(values.derived().reshaped()));
  }
}

void require_finite(double value, const char* function, const char* field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string(function) + ": " + field + " must be finite, got " +
                                std::to_string(value));
  }
}

Eigen::Isometry3d dh_transform(const DhRow& row, double q_rad) {
  const double cq = std::cos(q_rad);
  const double sq = std::sin(q_rad);
  const double ca = std::cos(row.alpha_rad);
  const double sa = std::sin(row.alpha_rad);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Rz(q) Tz(d) Tx(a) Rx(alpha), multiplied out.
  T.linear() << cq, -sq * ca, sq * sa,  //
      sq, cq * ca, -cq * sa,            //
      0.0, sa, ca;
  T.translation() << row.a_m * cq, row.a_m * sq, row.d_m;
  return T;
}

JointFrames joint_frames_unchecked(const Vector6d& q_rad) {
  JointFrames T_base_frame;
  T_base_frame[0] = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    T_base_frame[i + 1] =
        T_base_frame[i] * dh_transform(dh(i), q_rad(static_cast<Eigen::Index>(i)));
  }
  return T_base_frame;
}

Eigen::Isometry3d forward_kinematics_unchecked(const Vector6d& q_rad) {
  Eigen::Isometry3d T_base_flange = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    T_base_flange = T_base_flange * dh_transform(dh(i), q_rad(static_cast<Eigen::Index>(i)));
  }
  return T_base_flange;
}

Matrix6d jacobian_of_point(const JointFrames& T_base_frame, const Eigen::Vector3d& p_point_base) {
  Matrix6d J;
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    // Joint i+1 turns about z of DH frame i.
    const Eigen::Vector3d z_axis_base = T_base_frame[i].linear().col(2);
    const Eigen::Vector3d r_base = p_point_base - T_base_frame[i].translation();
    const auto col = static_cast<Eigen::Index>(i);
    J.block<3, 1>(0, col) = z_axis_base.cross(r_base);
    J.block<3, 1>(3, col) = z_axis_base;
  }
  return J;
}

double wrap_to_pi(double angle_rad) {
  return angle_rad - 2.0 * kPi * std::floor((angle_rad + kPi) / (2.0 * kPi));
}

double clamp_unit(double value) {
  return std::clamp(value, -1.0, 1.0);
}

bool pose_matches(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b) {
  if ((T_a.translation() - T_b.translation()).norm() > kIkPositionTolMeters) {
    return false;
  }
  const Eigen::AngleAxisd rotation_error(T_a.linear().transpose() * T_b.linear());
  return std::abs(rotation_error.angle()) <= kIkRotationTolRad;
}

bool already_found(const IkSolutions& solutions, const Vector6d& q_rad) {
  for (std::size_t k = 0; k < solutions.count; ++k) {
    if ((solutions.q_rad[k] - q_rad).cwiseAbs().maxCoeff() < 1e-9) {
      return true;
    }
  }
  return false;
}

void require_pose_finite(const Eigen::Isometry3d& T, const char* function, const char* field) {
  require_finite(T.matrix(), function, field);
}

}  // namespace

Eigen::Isometry3d gripper_flange_to_tcp() {
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();
  T_flange_tcp.translation() = Eigen::Vector3d(0.0, 0.0, kGripper2f140.tcp_z_m);
  return T_flange_tcp;
}

Eigen::Isometry3d forward_kinematics(const Vector6d& q_rad) {
  require_finite(q_rad, "forward_kinematics", "q_rad");
  return forward_kinematics_unchecked(q_rad);
}

Eigen::Isometry3d forward_kinematics(const Vector6d& q_rad, const Eigen::Isometry3d& T_flange_tcp) {
  require_finite(q_rad, "forward_kinematics", "q_rad");
  require_pose_finite(T_flange_tcp, "forward_kinematics", "T_flange_tcp");
  return forward_kinematics_unchecked(q_rad) * T_flange_tcp;
}

JointFrames joint_frames(const Vector6d& q_rad) {
  require_finite(q_rad, "joint_frames", "q_rad");
  return joint_frames_unchecked(q_rad);
}

Matrix6d geometric_jacobian(const Vector6d& q_rad) {
  require_finite(q_rad, "geometric_jacobian", "q_rad");
  const JointFrames T_base_frame = joint_frames_unchecked(q_rad);
  return jacobian_of_point(T_base_frame, T_base_frame[kNumJoints].translation());
}

Matrix6d geometric_jacobian(const Vector6d& q_rad, const Eigen::Isometry3d& T_flange_tcp) {
  require_finite(q_rad, "geometric_jacobian", "q_rad");
  require_pose_finite(T_flange_tcp, "geometric_jacobian", "T_flange_tcp");
  const JointFrames T_base_frame = joint_frames_unchecked(q_rad);
  const Eigen::Vector3d p_tcp_base = T_base_frame[kNumJoints] * T_flange_tcp.translation();
  return jacobian_of_point(T_base_frame, p_tcp_base);
}

// Closed form after Hawkins, "Analytic inverse kinematics for the Universal Robots UR-5/UR-10
// arms" (2013), in this file's DH convention:
//   q1: the wrist centre p05 = p - d6 z6 lies at distance d4 from the base z axis along z1;
//   q5: p . z1 = d4 + d6 cos q5;
//   q6: z1 seen from the flange is (s5 c6, -s5 s6, c5);
//   q2, q3, q4: a planar 2R arm (a2, a3) in frame 1 reaching the origin of frame 4.
IkSolutions inverse_kinematics(const Eigen::Isometry3d& T_base_flange, double q6_if_singular_rad) {
  require_pose_finite(T_base_flange, "inverse_kinematics", "T_base_flange");
  require_finite(q6_if_singular_rad, "inverse_kinematics", "q6_if_singular_rad");

  const double d4 = dh(3).d_m;
  const double d6 = dh(5).d_m;
  const double a2 = dh(1).a_m;
  const double a3 = dh(2).a_m;

  IkSolutions solutions;
  const Eigen::Matrix3d& R = T_base_flange.linear();
  const Eigen::Vector3d p_flange_base = T_base_flange.translation();
  const Eigen::Vector3d p_wrist_base = p_flange_base - d6 * R.col(2);

  const double r_wrist_m = std::hypot(p_wrist_base.x(), p_wrist_base.y());
  if (r_wrist_m < std::abs(d4) * (1.0 - kUnitSlack)) {
    return solutions;  // inside the shoulder cylinder
  }
  const double phi = std::atan2(p_wrist_base.y(), p_wrist_base.x());
  const double psi = std::acos(clamp_unit(d4 / r_wrist_m));

  for (const double q1_sign : {1.0, -1.0}) {
    const double q1 = phi + q1_sign * psi + kPi / 2.0;
    const double s1 = std::sin(q1);
    const double c1 = std::cos(q1);

    const double c5_raw = (p_flange_base.x() * s1 - p_flange_base.y() * c1 - d4) / d6;
    if (std::abs(c5_raw) > 1.0 + kUnitSlack) {
      continue;
    }
    const double q5_abs = std::acos(clamp_unit(c5_raw));

    for (const double q5_sign : {1.0, -1.0}) {
      const double q5 = q5_sign * q5_abs;
      const double s5 = std::sin(q5);
      double q6 = q6_if_singular_rad;
      if (std::abs(s5) > kWristSingularSin) {
        q6 = std::atan2((-R(0, 1) * s1 + R(1, 1) * c1) / s5, (R(0, 0) * s1 - R(1, 0) * c1) / s5);
      }

      const Eigen::Isometry3d T_1_4 = dh_transform(dh(0), q1).inverse() * T_base_flange *
                                      dh_transform(dh(5), q6).inverse() *
                                      dh_transform(dh(4), q5).inverse();
      const double x = T_1_4.translation().x();
      const double y = T_1_4.translation().y();
      const double c3_raw = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (std::abs(c3_raw) > 1.0 + kUnitSlack) {
        continue;
      }
      const double q3_abs = std::acos(clamp_unit(c3_raw));
      // Frame 4's x axis in frame 1 is at angle q2 + q3 + q4.
      const double q234 = std::atan2(T_1_4.linear()(1, 0), T_1_4.linear()(0, 0));

      for (const double q3_sign : {1.0, -1.0}) {
        const double q3 = q3_sign * q3_abs;
        const double q2 = std::atan2(y, x) - std::atan2(a3 * std::sin(q3), a2 + a3 * std::cos(q3));
        Vector6d q;
        q << q1, q2, q3, q234 - q2 - q3, q5, q6;
        q = q.unaryExpr(&wrap_to_pi);
        if (!pose_matches(forward_kinematics_unchecked(q), T_base_flange)) {
          continue;
        }
        if (already_found(solutions, q)) {
          continue;
        }
        solutions.q_rad[solutions.count++] = q;
      }
    }
  }
  return solutions;
}

IkSolutions inverse_kinematics(const Eigen::Isometry3d& T_base_tcp,
                               const Eigen::Isometry3d& T_flange_tcp, double q6_if_singular_rad) {
  require_pose_finite(T_base_tcp, "inverse_kinematics", "T_base_tcp");
  require_pose_finite(T_flange_tcp, "inverse_kinematics", "T_flange_tcp");
  return inverse_kinematics(T_base_tcp * T_flange_tcp.inverse(), q6_if_singular_rad);
}

std::optional<Vector6d> closest_solution(const IkSolutions& solutions, const Vector6d& q_seed_rad) {
  require_finite(q_seed_rad, "closest_solution", "q_seed_rad");
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    const double seed = q_seed_rad(static_cast<Eigen::Index>(i));
    if (seed < kUr5eJointLimits.position_min_rad[i] ||
        seed > kUr5eJointLimits.position_max_rad[i]) {
      throw std::invalid_argument("closest_solution: q_seed_rad[" + std::to_string(i) + "] = " +
                                  std::to_string(seed) + " rad is outside the joint limits");
    }
  }

  std::optional<Vector6d> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < std::min(solutions.count, IkSolutions::kMaxSolutions); ++k) {
    Vector6d q = solutions.q_rad[k];
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const double seed = q_seed_rad(row);
      double angle = q(row) + 2.0 * kPi * std::round((seed - q(row)) / (2.0 * kPi));
      // The nearest equivalent may poke past +-2 pi; step back one turn toward zero.
      if (angle > kUr5eJointLimits.position_max_rad[i]) {
        angle -= 2.0 * kPi;
      }
      if (angle < kUr5eJointLimits.position_min_rad[i]) {
        angle += 2.0 * kPi;
      }
      q(row) = angle;
    }
    const double distance = (q - q_seed_rad).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = q;
    }
  }
  return best;
}

Vector6d damped_least_squares(const Matrix6d& jacobian, const Vector6d& twist,
                              double damping_lambda) {
  require_finite(jacobian, "damped_least_squares", "jacobian");
  require_finite(twist, "damped_least_squares", "twist");
  if (!std::isfinite(damping_lambda) || damping_lambda < 0.0) {
    throw std::invalid_argument(
        "damped_least_squares: damping_lambda must be finite and >= 0, got " +
        std::to_string(damping_lambda));
  }
  const Matrix6d JJt_damped =
      jacobian * jacobian.transpose() + damping_lambda * damping_lambda * Matrix6d::Identity();
  // Symmetric positive (semi-)definite: LDLT, fixed size, no allocation.
  const Eigen::LDLT<Matrix6d> ldlt(JJt_damped);
  return jacobian.transpose() * ldlt.solve(twist);
}

}  // namespace wabench::robot
