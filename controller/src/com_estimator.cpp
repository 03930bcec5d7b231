#include "controller/com_estimator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace wabench::controller {

void ComAccumulator::reset() {
  count_ = 0;
  ata_.setZero();
  atb_.setZero();
  btb_ = 0.0;
}

void ComAccumulator::add(const Vec3& f, const Vec3& tau) {
  ata_ += f.squaredNorm() * Mat3::Identity() - f * f.transpose();
  atb_ += f.cross(tau);
  btb_ += tau.squaredNorm();
  ++count_;
}

namespace {

// r = sum over the first n eigen-directions (descending) of u (u . b) / lambda.
Vec3 partial_solve(const Mat3& u, const Vec3& lambda, const Vec3& atb, int n) {
  Vec3 r = Vec3::Zero();
  for (int i = 0; i < n; ++i) r += u.col(i) * (u.col(i).dot(atb) / lambda[i]);
  return r;
}

}  // namespace

ComSolution solve_com(const ComAccumulator& acc, double torque_noise_std_Nm, double max_std_m) {
  ComSolution s;
  s.samples = acc.count();
  s.noise_std_Nm = torque_noise_std_Nm;
  if (acc.count() == 0) {
    s.condition_number = std::numeric_limits<double>::infinity();
    s.unobservable_direction = Vec3::UnitZ();
    return s;
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(acc.ata());
  // Descending order; clamp rounding negatives.
  Vec3 lambda;
  Mat3 u;
  for (int i = 0; i < 3; ++i) {
    lambda[i] = std::max(0.0, eig.eigenvalues()[2 - i]);
    u.col(i) = eig.eigenvectors().col(2 - i);
  }
  for (int i = 0; i < 3; ++i) s.singular_values[i] = std::sqrt(lambda[i]);

  // Numerical rank first (relative to the largest), for the residual.
  const double eps = 1e-12 * std::max(lambda[0], std::numeric_limits<double>::min());
  int numerical_rank = 0;
  while (numerical_rank < 3 && lambda[numerical_rank] > eps) ++numerical_rank;
  const Vec3 r_num = partial_solve(u, lambda, acc.atb(), numerical_rank);
  // |tau - A r|^2 = b'b - 2 r'A'b + r'A'A r
  const double rss =
      std::max(0.0, acc.btb() - 2.0 * r_num.dot(acc.atb()) + r_num.dot(acc.ata() * r_num));
  const int dof = std::max(1, 3 * acc.count() - numerical_rank);
  s.residual_rms_Nm = std::sqrt(rss / dof);

  const double sigma = std::max(torque_noise_std_Nm, s.residual_rms_Nm);
  s.noise_std_Nm = sigma;
  int rank = 0;
  while (rank < numerical_rank && sigma / s.singular_values[rank] <= max_std_m) ++rank;
  s.rank = rank;
  s.r_m = partial_solve(u, lambda, acc.atb(), rank);
  for (int i = 0; i < rank; ++i)
    s.covariance_m2 += (sigma * sigma / lambda[i]) * u.col(i) * u.col(i).transpose();
  s.condition_number = s.singular_values[2] > 0.0 ? s.singular_values[0] / s.singular_values[2]
                                                  : std::numeric_limits<double>::infinity();
  if (rank < 3) s.unobservable_direction = u.col(2);
  return s;
}

Vec3 single_sample_com(const Vec3& f, const Vec3& tau) {
  const double f2 = f.squaredNorm();
  if (!(f2 > 0.0)) return Vec3::Zero();
  return f.cross(tau) / f2;
}

}  // namespace wabench::controller
