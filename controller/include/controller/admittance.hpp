#pragma once

#include <Eigen/Core>

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

/// Translational admittance, eqs. 1-3: M (pdd_a - pdd_ref) + B (pd_a - pd_ref) + K (p_a - p_ref)
/// = F_adm, with a piecewise-constant reference (pd_ref = pdd_ref = 0).
///
/// Discretization: exact zero-order hold per axis (the force held constant over dt), so a step
/// response matches the continuous one at the sample instants to rounding. When the
/// acceleration or speed limit binds, the velocity is clamped and the position advanced with the
/// trapezoid of the clamped velocities (semi-implicit). The spring acts on the virtual state
/// (p_a, v_a), never on the measured TCP. Real-time safe: no allocation, no throw in step().
class AdmittanceModel {
 public:
  explicit AdmittanceModel(const AdmittanceParams& params);

  /// Puts the virtual state at p_base [m] with velocity v_base [m/s].
  void reset(const Vec3& p_base, const Vec3& v_base = Vec3::Zero());

  /// Advances by dt [s] under the force f_adm_N [N] (base axes) about p_ref_base [m].
  /// Returns true when a speed or acceleration limit was active this step.
  bool step(const Vec3& f_adm_N, const Vec3& p_ref_base, double dt);

  const Vec3& position() const { return p_; }
  const Vec3& velocity() const { return v_; }
  const Vec3& acceleration() const { return a_; }
  const AdmittanceParams& params() const { return params_; }

 private:
  void discretize(double dt);

  AdmittanceParams params_;
  Vec3 damping_;
  Vec3 p_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Vec3 a_ = Vec3::Zero();
  double dt_discretized_ = -1.0;
  // Per axis: x+ = phi x + gamma u, x = (p - p_ref, v), u = force.
  Eigen::Matrix<double, 3, 4> phi_;
  Eigen::Matrix<double, 3, 2> gamma_;
};

/// 3x3 matrix exponential (scaling and squaring with a Taylor series), allocation-free.
Eigen::Matrix3d expm3(const Eigen::Matrix3d& a);

}  // namespace wabench::controller
