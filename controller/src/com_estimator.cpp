#include "controller/com_estimator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace wabench::controller {

void ComAccumulator::reset() {
  *this = ComAccumulator{};
}

void ComAccumulator::add(const Vec3& f, const Vec3& tau, const Vec3& lever,
                         const Vec3& force_residual) {
  ++count_;
  sum_f_ += f;
  sum_ff_ += f * f.transpose();
  sum_f_cross_tau_ += f.cross(tau);
  sum_tau_ += tau;
  sum_tau2_ += tau.squaredNorm();
  sum_lever_ += lever;
  sum_lever_f_ += lever * f.transpose();
  sum_tau_cross_lever_ += tau.cross(lever);
  sum_lever_lever_ += lever * lever.transpose();
  sum_residual_ += force_residual;
}

Vec3 ComAccumulator::mean_lever() const {
  return count_ > 0 ? Vec3(sum_lever_ / static_cast<double>(count_)) : Vec3::Zero();
}

Vec3 ComAccumulator::force_bias() const {
  return count_ > 0 ? Vec3(sum_residual_ / static_cast<double>(count_)) : Vec3::Zero();
}

ComNormalEquations ComAccumulator::normal_equations(bool remove_force_bias) const {
  ComNormalEquations s;
  s.count = count_;
  const double n = static_cast<double>(count_);
  const Vec3 b = remove_force_bias ? force_bias() : Vec3::Zero();
  s.extra_parameters = remove_force_bias ? 3 : 0;
  // f' = f - b, tau' = tau + lever x b, expanded over the sums.
  const Mat3 ff = sum_ff_ - sum_f_ * b.transpose() - b * sum_f_.transpose() + n * b * b.transpose();
  s.ata = ff.trace() * Mat3::Identity() - ff;
  s.atb = sum_f_cross_tau_ + (sum_lever_f_ * b - b * sum_lever_f_.trace()) - b.cross(sum_tau_) -
          b.cross(sum_lever_.cross(b));
  s.btb = sum_tau2_ + 2.0 * b.dot(sum_tau_cross_lever_) +
          b.squaredNorm() * sum_lever_lever_.trace() - b.dot(sum_lever_lever_ * b);
  s.sum_f = sum_f_ - n * b;
  return s;
}

void ComAccumulator::unbias(Vec3& f, Vec3& tau, const Vec3& lever) const {
  const Vec3 b = force_bias();
  f -= b;
  tau += lever.cross(b);
}

namespace {

// r = sum over the first n eigen-directions (descending) of u (u . b) / lambda.
Vec3 partial_solve(const Mat3& u, const Vec3& lambda, const Vec3& atb, int n) {
  Vec3 r = Vec3::Zero();
  for (int i = 0; i < n; ++i) r += u.col(i) * (u.col(i).dot(atb) / lambda[i]);
  return r;
}

}  // namespace

ComSolution solve_com(const ComNormalEquations& system, const ComNoiseModel& noise,
                      double max_std_m) {
  ComSolution s;
  s.samples = system.count;
  s.noise_std_Nm = noise.white_std_Nm;
  if (system.count == 0) {
    s.condition_number = std::numeric_limits<double>::infinity();
    s.unobservable_direction = Vec3::UnitZ();
    return s;
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(system.ata);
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
  const Vec3 r_num = partial_solve(u, lambda, system.atb, numerical_rank);
  // |tau - A r|^2 = b'b - 2 r'A'b + r'A'A r
  const double rss =
      std::max(0.0, system.btb - 2.0 * r_num.dot(system.atb) + r_num.dot(system.ata * r_num));
  const int dof = std::max(1, 3 * system.count - numerical_rank - system.extra_parameters);
  s.residual_rms_Nm = std::sqrt(rss / dof);

  const double residual_var = s.residual_rms_Nm * s.residual_rms_Nm * noise.filter_correlation;
  const double lever_var = noise.lever_std_Nm * noise.lever_std_Nm;
  const double sigma =
      std::max(noise.white_std_Nm, std::sqrt(std::max(0.0, residual_var - lever_var)));
  s.noise_std_Nm = sigma;
  // A constant torque bias d moves r by P A^T d = P [sum f]x d (A_k^T = [f_k]x).
  const Mat3 bias_map = skew(system.sum_f);
  const double bias_var = noise.torque_bias_std_Nm * noise.torque_bias_std_Nm;
  // The lever noise's share along u_i: what the force's change over the window gives of lambda_i.
  Vec3 lever_share = Vec3::Zero();
  for (int i = 0; i < 3 && lever_var > 0.0; ++i) {
    const double mean_part =
        (system.sum_f.squaredNorm() - std::pow(system.sum_f.dot(u.col(i)), 2)) / system.count;
    lever_share[i] = lambda[i] > 0.0 ? std::clamp(1.0 - mean_part / lambda[i], 0.0, 1.0) : 1.0;
  }
  // Variance along u_i: (sigma^2 + lever share) / lambda_i + bias_var |[sum f]x^T u_i|^2 /
  // lambda_i^2.
  const auto direction_var = [&](int i) {
    return (sigma * sigma + lever_var * lever_share[i]) / lambda[i] +
           bias_var * (bias_map.transpose() * u.col(i)).squaredNorm() / (lambda[i] * lambda[i]);
  };
  int rank = 0;
  while (rank < numerical_rank && std::sqrt(direction_var(rank)) <= max_std_m) ++rank;
  s.rank = rank;
  s.r_m = partial_solve(u, lambda, system.atb, rank);
  Mat3 p = Mat3::Zero();
  Mat3 p_lever = Mat3::Zero();
  for (int i = 0; i < rank; ++i) {
    p += u.col(i) * u.col(i).transpose() / lambda[i];
    p_lever += lever_share[i] * u.col(i) * u.col(i).transpose() / lambda[i];
  }
  const Mat3 pb = p * bias_map;
  s.covariance_m2 = sigma * sigma * p + lever_var * p_lever + bias_var * pb * pb.transpose();
  // Singular to working precision is singular: rounding leaves a tiny last singular value.
  s.condition_number = numerical_rank == 3 ? s.singular_values[0] / s.singular_values[2]
                                           : std::numeric_limits<double>::infinity();
  if (rank < 3) s.unobservable_direction = u.col(2);
  for (int i = rank; i < 3; ++i) s.unobservable_basis.col(i) = u.col(i);
  return s;
}

Vec3 axis_std(const Mat3& covariance_m2, const ComSolution& solution) {
  constexpr double kUnobservableShare = 0.1;
  Vec3 std_m;
  for (int a = 0; a < 3; ++a) {
    const double share = solution.unobservable_basis.row(a).norm();
    std_m[a] = share > kUnobservableShare ? std::numeric_limits<double>::quiet_NaN()
                                          : std::sqrt(std::max(0.0, covariance_m2(a, a)));
  }
  return std_m;
}

Vec3 single_sample_com(const Vec3& f, const Vec3& tau) {
  const double f2 = f.squaredNorm();
  if (!(f2 > 0.0)) return Vec3::Zero();
  return f.cross(tau) / f2;
}

}  // namespace wabench::controller
