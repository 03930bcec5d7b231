#include "controller/admittance.hpp"

#include <cmath>

namespace wabench::controller {

Eigen::Matrix3d expm3(const Eigen::Matrix3d& a) {
  // Scale so the norm is below 0.5, where 16 Taylor terms are exact to double rounding.
  const double norm = a.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Eigen::Matrix3d scaled = a / std::ldexp(1.0, squarings);
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d sum = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 16; ++k) {
    term = term * scaled / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

AdmittanceModel::AdmittanceModel(const AdmittanceParams& params, double period_s)
    : params_(params), damping_(params.damping()), period_s_(period_s) {
  discretize();
}

void AdmittanceModel::reset(const Vec3& p_base, const Vec3& v_base) {
  p_ = p_base;
  v_ = v_base;
  a_.setZero();
}

void AdmittanceModel::discretize() {
  const double dt = period_s_;
  // exp([[A, b], [0, 0]] dt) = [[phi, gamma], [0, 1]] for x' = A x + b u.
  for (int i = 0; i < 3; ++i) {
    const double m = params_.mass_kg[i];
    Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
    aug(0, 1) = 1.0;
    aug(1, 0) = -params_.stiffness_N_per_m[i] / m;
    aug(1, 1) = -damping_[i] / m;
    aug(1, 2) = 1.0 / m;
    const Eigen::Matrix3d e = expm3(aug * dt);
    phi_.block<1, 4>(i, 0) << e(0, 0), e(0, 1), e(1, 0), e(1, 1);
    gamma_.block<1, 2>(i, 0) << e(0, 2), e(1, 2);
  }
}

bool AdmittanceModel::step(const Vec3& f_adm_N, const Vec3& p_ref_base, int periods) {
  bool limited = false;
  for (int k = 0; k < periods; ++k) limited = advance(f_adm_N, p_ref_base) || limited;
  return limited;
}

bool AdmittanceModel::advance(const Vec3& f_adm_N, const Vec3& p_ref_base) {
  const double dt = period_s_;
  Vec3 p_next;
  Vec3 v_next;
  for (int i = 0; i < 3; ++i) {
    const double e = p_[i] - p_ref_base[i];
    p_next[i] = p_ref_base[i] + phi_(i, 0) * e + phi_(i, 1) * v_[i] + gamma_(i, 0) * f_adm_N[i];
    v_next[i] = phi_(i, 2) * e + phi_(i, 3) * v_[i] + gamma_(i, 1) * f_adm_N[i];
  }
  bool limited = false;
  Vec3 accel = (v_next - v_) / dt;
  if (accel.norm() > params_.max_accel_m_per_s2) {
    accel = clamp_norm(accel, params_.max_accel_m_per_s2);
    v_next = v_ + accel * dt;
    limited = true;
  }
  if (v_next.norm() > params_.max_speed_m_per_s) {
    v_next = clamp_norm(v_next, params_.max_speed_m_per_s);
    accel = (v_next - v_) / dt;
    limited = true;
  }
  if (limited) p_next = p_ + 0.5 * (v_ + v_next) * dt;
  p_ = p_next;
  v_ = v_next;
  a_ = accel;
  return limited;
}

}  // namespace wabench::controller
