#include "controller/com_estimator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace wabench::controller {

void ComAccumulator::reset() {
  *this = ComAccumulator{};
}

void ComAccumulator::add(const Vec3& f, const Vec3& tau, const Vec3& lever,
                         const Vec3& force_residual, const Vec3& s) {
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
  sum_s_ += s;
  sum_fs_ += f * s.transpose();
  sum_ss_ += s * s.transpose();
  sum_prefix_ += prefix_s_;
  sum_j_prefix_ += static_cast<double>(count_) * prefix_s_;
  sum_prefix_prefix_ += prefix_s_ * prefix_s_.transpose();
  prefix_s_ += s;
}

Vec3 ComAccumulator::mean_lever() const {
  return count_ > 0 ? Vec3(sum_lever_ / static_cast<double>(count_)) : Vec3::Zero();
}

Vec3 ComAccumulator::force_bias() const {
  return count_ > 0 ? Vec3(sum_residual_ / static_cast<double>(count_)) : Vec3::Zero();
}

Vec3 ComAccumulator::force_bias(double mass_kg) const {
  return count_ > 0 ? Vec3((sum_f_ + mass_kg * sum_s_) / static_cast<double>(count_))
                    : Vec3::Zero();
}

Mat3 ComAccumulator::residual_scatter(double mass_kg) const {
  if (count_ == 0) return Mat3::Zero();
  const double m = mass_kg;
  const Mat3 ee = sum_ff_ + m * (sum_fs_ + sum_fs_.transpose()) + m * m * sum_ss_;
  const Vec3 e = sum_f_ + m * sum_s_;
  return ee - e * e.transpose() / static_cast<double>(count_);
}

void remove_force_error(ComNormalEquations& system, const Mat3& scatter, const Vec3& lever) {
  const Mat3 M = scatter.trace() * Mat3::Identity() - scatter;
  system.ata -= M;
  system.atb += M * lever;
  system.btb = std::max(0.0, system.btb - lever.dot(M * lever));
  system.sum_ff -= scatter;
}

Vec3 ComAccumulator::mean_specific_force() const {
  return count_ > 0 ? Vec3(sum_s_ / static_cast<double>(count_)) : Vec3::Zero();
}

ComAccumulator::MotionMass ComAccumulator::motion_mass(const Vec3& up) const {
  MotionMass m;
  if (count_ < 2) return m;
  const double n = static_cast<double>(count_);
  // Scatter about the means, projected normal to up: H C H with H = I - up up^T.
  const Mat3 h = Mat3::Identity() - up * up.transpose();
  const Mat3 c_fs = h * (sum_fs_ - sum_f_ * sum_s_.transpose() / n) * h;
  const Mat3 c_ss = h * (sum_ss_ - sum_s_ * sum_s_.transpose() / n) * h;
  const Mat3 c_ff = h * (sum_ff_ - sum_f_ * sum_f_.transpose() / n) * h;
  const double den = c_ss.trace();
  if (!(den > 0.0)) return m;
  m.mass_kg = -c_fs.trace() / den;
  m.information_m2_per_s4 = den;
  // sum |df + m ds|^2 over the two horizontal axes.
  const double rss =
      std::max(0.0, c_ff.trace() + 2.0 * m.mass_kg * c_fs.trace() + m.mass_kg * m.mass_kg * den);
  m.noise_std_N = std::sqrt(rss / std::max(1.0, 2.0 * n - 2.0));
  // X_j = (P_n - P_(j-1)) - (n - j + 1) mean(s), horizontal: sum |X_j|^2 from the prefix sums.
  const Vec3 total = h * prefix_s_;
  const Vec3 mean = h * sum_s_ / n;
  const Vec3 sp = h * sum_prefix_;
  const double tails2 =
      n * total.squaredNorm() - 2.0 * total.dot(sp) + (h * sum_prefix_prefix_ * h).trace();
  // sum (n - j + 1) (P_n - P_(j-1)) = P_n n (n + 1) / 2 - ((n + 1) sum P_(j-1) - sum j P_(j-1)).
  const Vec3 weighted = total * (n * (n + 1.0) / 2.0) - ((n + 1.0) * sp - h * sum_j_prefix_);
  const double counts2 = n * (n + 1.0) * (2.0 * n + 1.0) / 6.0;
  m.walk_m2_per_s4 =
      std::max(0.0, tails2 - 2.0 * mean.dot(weighted) + mean.squaredNorm() * counts2);
  m.valid = true;
  return m;
}

ComNormalEquations ComAccumulator::normal_equations(bool remove_force_bias) const {
  ComNormalEquations s = normal_equations_without(remove_force_bias ? force_bias() : Vec3::Zero());
  s.extra_parameters = remove_force_bias ? 3 : 0;
  s.force_bias_removed = remove_force_bias;
  return s;
}

ComNormalEquations ComAccumulator::normal_equations_without(const Vec3& b) const {
  ComNormalEquations s;
  s.count = count_;
  const double n = static_cast<double>(count_);
  s.extra_parameters = 3;
  s.force_bias_removed = true;
  // f' = f - b, tau' = tau + lever x b, expanded over the sums.
  const Mat3 ff = sum_ff_ - sum_f_ * b.transpose() - b * sum_f_.transpose() + n * b * b.transpose();
  s.ata = ff.trace() * Mat3::Identity() - ff;
  s.atb = sum_f_cross_tau_ + (sum_lever_f_ * b - b * sum_lever_f_.trace()) - b.cross(sum_tau_) -
          b.cross(sum_lever_.cross(b));
  s.btb = sum_tau2_ + 2.0 * b.dot(sum_tau_cross_lever_) +
          b.squaredNorm() * sum_lever_lever_.trace() - b.dot(sum_lever_lever_ * b);
  s.sum_f = sum_f_ - n * b;
  s.sum_tau = sum_tau_ + sum_lever_.cross(b);
  s.sum_ff = ff;
  return s;
}

void ComAccumulator::unbias(Vec3& f, Vec3& tau, const Vec3& lever) const {
  const Vec3 b = force_bias();
  f -= b;
  tau += lever.cross(b);
}

namespace {

// The eigen-decomposition in descending order (rounding negatives clamped), the singular values
// into s, and the numerical rank: the eigenvalues above 1e-12 of the largest.
int descending(const Eigen::SelfAdjointEigenSolver<Mat3>& eig, Vec3& lambda, Mat3& u,
               ComSolution& s) {
  for (int i = 0; i < 3; ++i) {
    lambda[i] = std::max(0.0, eig.eigenvalues()[2 - i]);
    u.col(i) = eig.eigenvectors().col(2 - i);
  }
  for (int i = 0; i < 3; ++i) s.singular_values[i] = std::sqrt(lambda[i]);
  const double eps = 1e-12 * std::max(lambda[0], std::numeric_limits<double>::min());
  int rank = 0;
  while (rank < 3 && lambda[rank] > eps) ++rank;
  return rank;
}

// The condition number (singular to working precision is singular: rounding leaves a tiny last
// singular value) and the unobservable directions u_rank..u_2 of a solution of rank `rank`.
void set_observability(const Mat3& u, int numerical_rank, int rank, ComSolution& s) {
  s.condition_number = numerical_rank == 3 ? s.singular_values[0] / s.singular_values[2]
                                           : std::numeric_limits<double>::infinity();
  if (rank < 3) s.unobservable_direction = u.col(2);
  for (int i = rank; i < 3; ++i) s.unobservable_basis.col(i) = u.col(i);
}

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
  Vec3 lambda;
  Mat3 u;
  // Numerical rank first (relative to the largest), for the residual.
  const int numerical_rank = descending(eig, lambda, u, s);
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
  set_observability(u, numerical_rank, rank, s);
  return s;
}

namespace {

// sum_k [f_k]x Q [f_k]x^T from the scatter S = sum_k f_k f_k^T: [f]x = sum_i f_i [e_i]x.
Mat3 skew_sandwich(const Mat3& scatter, const Mat3& q) {
  Mat3 out = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    const Mat3 ei = skew(Vec3::Unit(i));
    for (int j = 0; j < 3; ++j) out += scatter(i, j) * ei * q * skew(Vec3::Unit(j)).transpose();
  }
  return out;
}

// K = C (n C + white_var I)^-1 through C's eigen-decomposition (C may be singular). The
// iterative solver: the closed form loses the eigenvectors of nearly equal eigenvalues, which a
// prior of a drift std on every axis has.
Mat3 bias_gain(const Mat3& bias_cov, double n, double white_var) {
  const Eigen::SelfAdjointEigenSolver<Mat3> prior(bias_cov);
  Vec3 gain;
  for (int i = 0; i < 3; ++i) {
    const double c = std::max(0.0, prior.eigenvalues()[i]);
    gain[i] = c > 0.0 ? c / (n * c + white_var) : 0.0;
  }
  return prior.eigenvectors() * gain.asDiagonal() * prior.eigenvectors().transpose();
}

// Each direction on its own, by its std under `full`: the prior can leave a direction of large
// lambda less certain than one of smaller lambda. Reorders u and lambda with the observable ones
// first (in lambda order) and returns their number.
int keep_observable(const Mat3& full, int numerical_rank, double max_std_m, Mat3& u, Vec3& lambda) {
  Mat3 ordered = Mat3::Zero();
  Vec3 ordered_lambda = Vec3::Ones();
  std::array<bool, 3> kept{false, false, false};
  int rank = 0;
  for (int i = 0; i < numerical_rank; ++i) {
    if (std::sqrt(std::max(0.0, u.col(i).dot(full * u.col(i)))) > max_std_m) continue;
    kept[static_cast<std::size_t>(i)] = true;
    ordered.col(rank) = u.col(i);
    ordered_lambda[rank] = lambda[i];
    ++rank;
  }
  int next = rank;
  for (int i = 0; i < 3; ++i)
    if (!kept[static_cast<std::size_t>(i)]) ordered.col(next++) = u.col(i);
  u = ordered;
  lambda = ordered_lambda;
  return rank;
}

}  // namespace

ComSolution solve_com_with_torque_bias(const ComNormalEquations& system, const ComBiasModel& model,
                                       double max_std_m) {
  ComSolution s;
  s.samples = system.count;
  if (system.count == 0) {
    s.condition_number = std::numeric_limits<double>::infinity();
    s.unobservable_direction = Vec3::UnitZ();
    return s;
  }
  const double n = static_cast<double>(system.count);
  // The torque residual's covariance per raw sample from force-like noise: the force noise at
  // r + lever, the inertial noise at its own arm.
  const Mat3 rs = skew(model.com_from_sensor_m);
  const Mat3 ra = skew(model.inertial_arm_m);
  const Mat3 q = model.force_noise_std_N * model.force_noise_std_N * rs * rs.transpose() +
                 model.inertial_noise_std_N * model.inertial_noise_std_N * ra * ra.transpose();
  const double tau_var = model.torque_noise_std_Nm * model.torque_noise_std_Nm;
  // Per-component noise of one raw sample's residual, the weight the prior is set against.
  const double white_var = tau_var + q.trace() / 3.0;
  const Mat3& bias_cov = model.torque_bias_cov_Nm2;
  // d = K (sum tau + [sum f]x r), K = C_d (n C_d + sigma^2 I)^-1: 0 without a prior, I / n for a
  // free bias.
  const Mat3 k = bias_gain(bias_cov, n, white_var);
  const Mat3 sf = skew(system.sum_f);
  const Mat3 b = sf * k;
  Mat3 m = system.ata + b * sf;
  m = 0.5 * (m + m.transpose());
  const Vec3 rhs = system.atb - b * system.sum_tau;

  // Iterative, as above: two excited axes give nearly equal eigenvalues.
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(m);
  Vec3 lambda;
  Mat3 u;
  const int numerical_rank = descending(eig, lambda, u, s);

  // Residual of the joint fit, sum |tau - r x f - d|^2.
  const auto residual_ss = [&](const Vec3& r) {
    const Vec3 d = k * (system.sum_tau + sf * r);
    return std::max(0.0, system.btb - 2.0 * system.atb.dot(r) - 2.0 * system.sum_tau.dot(d) +
                             r.dot(system.ata * r) - 2.0 * d.dot(sf * r) + n * d.squaredNorm());
  };
  const Vec3 r_num = partial_solve(u, lambda, rhs, numerical_rank);
  const int bias_parameters = k.norm() > 0.0 ? 3 : 0;
  const int dof =
      std::max(1, 3 * system.count - numerical_rank - system.extra_parameters - bias_parameters);
  s.residual_rms_Nm = std::sqrt(residual_ss(r_num) / dof);
  // Model error widens the noise where the residual (filtered samples) is larger than expected.
  const double expected_var = model.expected_residual_var_Nm2;
  const double widen = expected_var > 0.0
                           ? std::max(1.0, s.residual_rms_Nm * s.residual_rms_Nm / expected_var)
                           : 1.0;
  s.noise_std_Nm = std::sqrt(widen * white_var);

  // r_hat = M^-1 sum_k G_k tau_k, G_k = [f_k]x - B: its covariance is
  // M^-1 (sum G_k N_k G_k^T + (sum G_k) C_d (sum G_k)^T) M^-1.
  const Mat3 sum_ggt = system.ata - sf * b.transpose() - b * sf.transpose() + n * b * b.transpose();
  Mat3 force_part;
  if (system.force_bias_removed) {
    // The bias removal takes the force noise's mean out: only its change about the mean acts.
    const Mat3 centred = system.sum_ff - system.sum_f * system.sum_f.transpose() / n;
    force_part = skew_sandwich(centred, q);
  } else {
    force_part = skew_sandwich(system.sum_ff, q) - sf * q * b.transpose() - b * q * sf.transpose() +
                 n * b * q * b.transpose();
  }
  const Mat3 noise = widen * (tau_var * sum_ggt + force_part);
  const Mat3 sum_g = sf - n * b;
  const Mat3 bias = sum_g * bias_cov * sum_g.transpose();
  const auto covariance = [&](int rank) {
    Mat3 p = Mat3::Zero();
    for (int i = 0; i < rank; ++i) p += u.col(i) * u.col(i).transpose() / lambda[i];
    return Mat3(p * (noise + bias) * p);
  };
  const int rank =
      keep_observable(covariance(numerical_rank), numerical_rank, max_std_m, u, lambda);
  s.rank = rank;
  s.r_m = partial_solve(u, lambda, rhs, rank);
  s.covariance_m2 = covariance(rank);
  set_observability(u, numerical_rank, rank, s);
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
