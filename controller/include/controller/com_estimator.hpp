#pragma once

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

/// Normal equations of the stacked system of eqs. 15-16, tau_k = -[f_k]x r, accumulated one
/// sample at a time: A^T A = sum(|f|^2 I - f f^T), A^T tau = sum(f x tau), plus sum |tau|^2 for
/// the residual. O(1) memory whatever the window; real-time safe.
class ComAccumulator {
 public:
  void reset();
  /// Adds one sample: force f [N] and torque about the TCP tau [N m], base axes.
  void add(const Vec3& f_base, const Vec3& tau_tcp_base);

  int count() const { return count_; }
  const Mat3& ata() const { return ata_; }
  const Vec3& atb() const { return atb_; }
  double btb() const { return btb_; }

 private:
  int count_ = 0;
  Mat3 ata_ = Mat3::Zero();
  Vec3 atb_ = Vec3::Zero();
  double btb_ = 0.0;
};

/// Solution of the CoM system with its quality.
struct ComSolution {
  Vec3 r_m = Vec3::Zero();              ///< CoM offset from the TCP, base axes [m]; zero along
                                        ///< unobservable directions
  Mat3 covariance_m2 = Mat3::Zero();    ///< sigma^2 sum_i u_i u_i^T / lambda_i over observable i
  Vec3 singular_values = Vec3::Zero();  ///< of A, descending [N]
  double condition_number = 0.0;        ///< sigma_max / sigma_min of A (inf when rank < 3)
  int rank = 0;                         ///< number of observable directions
  Vec3 unobservable_direction = Vec3::Zero();  ///< unit vector of the least observable
                                               ///< direction when rank < 3 (Lemma 1), else 0
  double noise_std_Nm = 0.0;                   ///< torque noise used for the decision [N m]
  double residual_rms_Nm = 0.0;                ///< rms of tau - r x f per component [N m]
  int samples = 0;
};

/// Solves the accumulated system through the eigen-decomposition of A^T A. A direction u_i is
/// observable when the standard deviation it would carry, sigma / sigma_i(A), is below
/// max_std_m, with sigma the larger of the stated torque noise floor and the residual rms
/// (so model error widens the tolerance). Real-time safe.
ComSolution solve_com(const ComAccumulator& acc, double torque_noise_std_Nm, double max_std_m);

/// The minimum-norm single-sample solution of tau = r x f: r = (f x tau) / |f|^2, which is
/// perpendicular to f (Lemma 1: the part along f is unknowable from one sample). For f along z
/// it is the paper's closed form r = (-tau_y / f_z, tau_x / f_z, 0).
Vec3 single_sample_com(const Vec3& f_base, const Vec3& tau_tcp_base);

}  // namespace wabench::controller
