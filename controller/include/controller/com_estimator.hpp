#pragma once

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

/// Normal equations of the stacked system of eqs. 15-16, tau_k = -[f_k]x r:
/// A^T A = sum(|f|^2 I - f f^T), A^T tau = sum(f x tau), plus sum |tau|^2 for the residual.
struct ComNormalEquations {
  Mat3 ata = Mat3::Zero();
  Vec3 atb = Vec3::Zero();
  double btb = 0.0;
  int count = 0;
  int extra_parameters = 0;         ///< parameters estimated besides r (3 with the force bias)
  Vec3 sum_f = Vec3::Zero();        ///< sum of the forces [N], for the effect of a torque bias
  Vec3 sum_tau = Vec3::Zero();      ///< sum of the torques [N m], for a torque bias estimated
  Mat3 sum_ff = Mat3::Zero();       ///< sum of f f^T [N^2]
  bool force_bias_removed = false;  ///< f is f - b, b the window's mean force residual
};

/// The noise the CoM window's torques carry, for the covariance and the rank decision.
struct ComNoiseModel {
  /// White noise per raw sample of the torque about the TCP [N m]: the sensor's torque noise and
  /// its force noise times the lever; a larger residual (model error) replaces it.
  double white_std_Nm = 0.0;
  /// Filtered samples per independent one: the filter's 1 / sum(h_k^2) (1 for raw samples). It
  /// scales the residual of the filtered samples back to raw-sample noise.
  double filter_correlation = 1.0;
  /// Standard deviation of a torque bias constant over the window: the sensor's torque drift
  /// since the last tare and the tare's own error [N m].
  double torque_bias_std_Nm = 0.0;
  /// Force noise times the lever, per raw sample, when the window's force bias is removed [N m]
  /// (else it is part of white_std_Nm). Removing the bias takes its mean over the window out, so
  /// it reaches r only through the force's change over the window: along u_i its variance is
  /// lever_std^2 (1 - lambda_mean,i / lambda_i) / lambda_i, lambda_mean,i the share of lambda_i
  /// the window's mean force gives. The residual carries it whole, so it is taken off the
  /// residual before the residual may widen sigma.
  double lever_std_Nm = 0.0;
};

/// Sums of one CoM window, one sample at a time, in O(1) memory whatever its length; real-time
/// safe. Besides the plain system it keeps the moments that remove a constant force-sensor bias
/// b afterwards: with f' = f - b and tau' = tau + lever x b (the torque about the TCP was moved
/// there with the biased force), every sum over f' and tau' expands into sums over f, tau and
/// the lever. b is the window's mean force residual f + m_hat s, which a rigid payload in
/// translation makes zero: what remains is drift since the tare.
class ComAccumulator {
 public:
  void reset();
  /// Adds one sample: force f [N] and torque about the TCP tau [N m], base axes.
  void add(const Vec3& f_base, const Vec3& tau_tcp_base) {
    add(f_base, tau_tcp_base, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
  }
  /// The same with the lever p_tcp - p_sensor [m] the torque was moved by, the force residual
  /// f + m_hat s [N] (for normal_equations(true)) and the specific force s = a - g [m/s^2] (for
  /// force_bias(m) and motion_mass()).
  void add(const Vec3& f_base, const Vec3& tau_tcp_base, const Vec3& lever_base,
           const Vec3& force_residual_base, const Vec3& specific_force_base);

  int count() const { return count_; }
  /// Mean lever p_tcp - p_sensor of the samples [m] (the force noise's arm in the torque).
  Vec3 mean_lever() const;
  /// Mean force residual: the force bias normal_equations(true) removes [N].
  Vec3 force_bias() const;
  /// The force bias mean(f + m s) for the mass m instead of the samples' m_hat [N].
  Vec3 force_bias(double mass_kg) const;
  /// Mean specific force of the samples [m/s^2].
  Vec3 mean_specific_force() const;
  /// Scatter about its mean of the force residual f + m s for the mass m: sum (e - mean e)(e -
  /// mean e)^T [N^2]. For a rigid payload in translation it is the measured force's own error
  /// within the window (the drift and the noise), which the torque fit takes as regressor.
  Mat3 residual_scatter(double mass_kg) const;
  /// The system over the samples as given, or with force_bias() removed from each.
  ComNormalEquations normal_equations(bool remove_force_bias) const;
  /// The system with the force bias b removed from each sample (f' = f - b, tau' = tau + lever x
  /// b).
  ComNormalEquations normal_equations_without(const Vec3& bias_base) const;
  /// Sample (f', tau') with force_bias() so far removed, for per-sample estimates.
  void unbias(Vec3& f_base, Vec3& tau_tcp_base, const Vec3& lever_base) const;

  /// Eq. 8 from the window's motion alone: m = -sum(df . ds) / sum(|ds|^2) over the parts of the
  /// force's and the specific force's changes about their means normal to `up`. A constant force
  /// bias (drift since the tare) drops out with the means, so under a horizontal excitation this
  /// mass carries no tare drift. information_m2_per_s4 is sum(|ds|^2); noise_std_N the per-sample
  /// rms of df + m ds per horizontal axis (filtered samples).
  struct MotionMass {
    double mass_kg = 0.0;
    double information_m2_per_s4 = 0.0;
    double noise_std_N = 0.0;
    /// sum over samples j of |X_j|^2, X_j = sum over k >= j of ds_k (horizontal): a force random
    /// walk of rate q moves the mass by q^2 dt walk_m2_per_s4 / information^2 in variance.
    double walk_m2_per_s4 = 0.0;
    bool valid = false;
  };
  MotionMass motion_mass(const Vec3& up) const;

 private:
  int count_ = 0;
  Vec3 sum_f_ = Vec3::Zero();
  Mat3 sum_ff_ = Mat3::Zero();  // f f^T
  Vec3 sum_f_cross_tau_ = Vec3::Zero();
  Vec3 sum_tau_ = Vec3::Zero();
  double sum_tau2_ = 0.0;
  Vec3 sum_lever_ = Vec3::Zero();
  Mat3 sum_lever_f_ = Mat3::Zero();  // lever f^T
  Vec3 sum_tau_cross_lever_ = Vec3::Zero();
  Mat3 sum_lever_lever_ = Mat3::Zero();
  Vec3 sum_residual_ = Vec3::Zero();
  Vec3 sum_s_ = Vec3::Zero();
  Mat3 sum_fs_ = Mat3::Zero();  // f s^T
  Mat3 sum_ss_ = Mat3::Zero();  // s s^T
  // Prefix sums P_j = s_1 + ... + s_j, for the random walk's share of the motion mass: sums over
  // j of P_(j-1), j P_(j-1) and P_(j-1) P_(j-1)^T.
  Vec3 prefix_s_ = Vec3::Zero();
  Vec3 sum_prefix_ = Vec3::Zero();
  Vec3 sum_j_prefix_ = Vec3::Zero();
  Mat3 sum_prefix_prefix_ = Mat3::Zero();
};

/// Takes the force error's share out of a system whose force bias was removed (errors in
/// variables): a force error e in the regressor adds sum(|e|^2 I - e e^T) = M to A^T A and, as
/// the torque was moved to the TCP with the erroneous force (tau carries -lever x e), -M lever to
/// A^T tau and lever^T M lever to sum |tau|^2. With `scatter` = sum e e^T those are removed: r is
/// then free of the attenuation a drifting force gives (r shrinks by about M / A^T A, which a
/// light payload's small excitation force makes large). The scatter comes from
/// ComAccumulator::residual_scatter.
void remove_force_error(ComNormalEquations& system, const Mat3& scatter, const Vec3& lever);

/// Solution of the CoM system with its quality.
struct ComSolution {
  Vec3 r_m = Vec3::Zero();              ///< CoM offset from the TCP, base axes [m]; zero along
                                        ///< unobservable directions
  Mat3 covariance_m2 = Mat3::Zero();    ///< of r over the observable directions: white noise
                                        ///< sigma^2 P + torque bias s_b^2 P [sum f]x [sum f]x^T P,
                                        ///< P = sum_i u_i u_i^T / lambda_i over observable i
  Vec3 singular_values = Vec3::Zero();  ///< of A, descending [N]
  double condition_number = 0.0;        ///< sigma_max / sigma_min of A (inf when singular)
  int rank = 0;                         ///< number of observable directions
  Vec3 unobservable_direction = Vec3::Zero();  ///< unit vector of the least observable
                                               ///< direction when rank < 3 (Lemma 1), else 0
  Mat3 unobservable_basis = Mat3::Zero();      ///< columns rank..2: the unobservable directions
  double noise_std_Nm = 0.0;                   ///< torque noise used for the decision [N m]
  double residual_rms_Nm = 0.0;                ///< rms of tau - r x f per component [N m]
  int samples = 0;
};

/// Solves the system through the eigen-decomposition of A^T A. A direction u_i is observable
/// when the standard deviation it would carry under `noise` is below max_std_m: white noise
/// sigma^2 / lambda_i, sigma the larger of noise.white_std_Nm and the residual rms times
/// sqrt(filter_correlation) (so model error widens it), plus the torque bias's share. Real-time
/// safe.
ComSolution solve_com(const ComNormalEquations& system, const ComNoiseModel& noise,
                      double max_std_m);
/// White noise only, samples independent: the paper's decision with a noise floor.
inline ComSolution solve_com(const ComNormalEquations& system, double torque_noise_std_Nm,
                             double max_std_m) {
  ComNoiseModel white;
  white.white_std_Nm = torque_noise_std_Nm;
  return solve_com(system, white, max_std_m);
}
/// The plain system of the accumulated samples (no bias removed).
inline ComSolution solve_com(const ComAccumulator& acc, double torque_noise_std_Nm,
                             double max_std_m) {
  return solve_com(acc.normal_equations(false), torque_noise_std_Nm, max_std_m);
}

/// What the joint estimate of r and a constant torque bias d needs besides the sums.
struct ComBiasModel {
  /// Prior covariance of d: the torque drift since the tare, the tare's own error and the
  /// mass error's torque (m_hat - m) r x mean(s) [N^2 m^2].
  Mat3 torque_bias_cov_Nm2 = Mat3::Zero();
  /// Torque and force noise per raw sample [N m, N], white or its equivalent: a drift of rate q
  /// within the window acts on a regressor of angular frequency w as white noise of variance
  /// q^2 / (w^2 dt).
  double torque_noise_std_Nm = 0.0;
  double force_noise_std_N = 0.0;
  /// The accelerometer's noise through the tool's inertial force, which its removal puts in the
  /// force at the tool's CoM [N per sample], and that force's arm in the torque residual, the
  /// payload's CoM less the tool's, both from the sensor [m].
  double inertial_noise_std_N = 0.0;
  Vec3 inertial_arm_m = Vec3::Zero();
  /// The residual's variance per component the noise should leave on the (filtered) samples;
  /// a larger one widens the covariance (model error) [N^2 m^2]. 0: never widened.
  double expected_residual_var_Nm2 = 0.0;
  /// The CoM seen from the sensor, r + lever [m]: the force noise's arm in the torque residual
  /// (tau - r x f carries -(r + lever) x n_f).
  Vec3 com_from_sensor_m = Vec3::Zero();
};

/// r and a constant torque bias d together: tau_k = r x f_k + d + noise, d with the prior
/// covariance of `model` (the maximum a posteriori estimate). Gravity alone leaves d and r's
/// part normal to the mean force confounded (the prior then decides, as the calibrated model's
/// covariance does); the window's changes of f (a horizontal excitation in two directions)
/// measure r free of d. The covariance is the estimator's own: white torque noise, the force
/// noise through r + lever (only its change over the window when the force bias is removed),
/// and the prior's bias, widened by the residual where it is larger. Real-time safe.
ComSolution solve_com_with_torque_bias(const ComNormalEquations& system, const ComBiasModel& model,
                                       double max_std_m);

/// Standard deviation per base axis from a covariance of r; NaN (no std) on an axis the
/// unobservable directions reach (their share of the axis above 0.1), never a tiny one.
Vec3 axis_std(const Mat3& covariance_m2, const ComSolution& solution);

/// The minimum-norm single-sample solution of tau = r x f: r = (f x tau) / |f|^2, which is
/// perpendicular to f (Lemma 1: the part along f is unknowable from one sample). For f along z
/// it is the paper's closed form r = (-tau_y / f_z, tau_x / f_z, 0).
Vec3 single_sample_com(const Vec3& f_base, const Vec3& tau_tcp_base);

}  // namespace wabench::controller
