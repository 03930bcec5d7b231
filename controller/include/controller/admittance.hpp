#pragma once

#include <Eigen/Core>

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

/// Translational admittance, eqs. 1-3: M (pdd_a - pdd_ref) + B (pd_a - pd_ref) + K (p_a - p_ref)
/// = F_adm, with a piecewise-constant reference (pd_ref = pdd_ref = 0).
///
/// Discretization: exact zero-order hold per axis (the force held constant over one period),
/// computed once at construction for the controller's fixed period, so a step response matches
/// the continuous one at the sample instants to rounding. When the
/// acceleration or speed limit binds, the velocity is clamped and the position advanced with the
/// trapezoid of the clamped velocities (semi-implicit). The spring acts on the virtual state
/// (p_a, v_a), never on the measured TCP. Real-time safe: no allocation, no throw in step().
class AdmittanceModel {
 public:
  /// Discretizes for period_s [s] (> 0; the caller validates it).
  AdmittanceModel(const AdmittanceParams& params, double period_s);

  /// Puts the virtual state at p_base [m] with velocity v_base [m/s].
  void reset(const Vec3& p_base, const Vec3& v_base = Vec3::Zero());

  /// Advances `periods` (>= 1) periods under the force f_adm_N [N] (base axes), held over all of
  /// them, about p_ref_base [m]. Returns true when a speed or acceleration limit was active.
  bool step(const Vec3& f_adm_N, const Vec3& p_ref_base, int periods = 1);

  const Vec3& position() const { return p_; }
  const Vec3& velocity() const { return v_; }
  const Vec3& acceleration() const { return a_; }
  const AdmittanceParams& params() const { return params_; }
  double period_s() const { return period_s_; }

 private:
  void discretize();
  bool advance(const Vec3& f_adm_N, const Vec3& p_ref_base);

  AdmittanceParams params_;
  Vec3 damping_;
  Vec3 p_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Vec3 a_ = Vec3::Zero();
  double period_s_;
  // Per axis: x+ = phi x + gamma u, x = (p - p_ref, v), u = force.
  Eigen::Matrix<double, 3, 4> phi_;
  Eigen::Matrix<double, 3, 2> gamma_;
};

/// 3x3 matrix exponential (scaling and squaring with a Taylor series), allocation-free.
Eigen::Matrix3d expm3(const Eigen::Matrix3d& a);

}  // namespace wabench::controller
