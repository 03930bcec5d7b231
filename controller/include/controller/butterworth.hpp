#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace wabench::controller {

/// Second-order Butterworth low-pass on N channels (bilinear transform, pre-warped at the
/// cut-off), direct form II transposed. One design serves force, torque and acceleration, so all
/// three carry the same group delay (about sqrt(2) / (2 pi f_c) at low frequency).
/// Real-time safe.
template <int N>
class Butterworth2 {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  Butterworth2() = default;

  /// Designs the filter for cut-off cutoff_Hz at sample period period_s (cutoff < Nyquist).
  Butterworth2(double cutoff_Hz, double period_s) {
    const double k = std::tan(M_PI * cutoff_Hz * period_s);
    const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
    b0_ = k * k * norm;
    b1_ = 2.0 * b0_;
    b2_ = b0_;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  }

  /// Starts in steady state at x (no start-up transient).
  void reset(const Vector& x) {
    z1_ = (1.0 - b0_) * x;
    z2_ = (b2_ - a2_) * x;
    y_ = x;
    primed_ = true;
  }

  const Vector& update(const Vector& x) {
    if (!primed_) reset(x);
    y_ = b0_ * x + z1_;
    z1_ = b1_ * x - a1_ * y_ + z2_;
    z2_ = b2_ * x - a2_ * y_;
    return y_;
  }

  void clear() { primed_ = false; }
  const Vector& value() const { return y_; }

 private:
  double b0_ = 1.0, b1_ = 0.0, b2_ = 0.0, a1_ = 0.0, a2_ = 0.0;
  Vector z1_ = Vector::Zero();
  Vector z2_ = Vector::Zero();
  Vector y_ = Vector::Zero();
  bool primed_ = false;
};

/// Sum of the squared impulse response of Butterworth2(cutoff_Hz, period_s): the share of a white
/// noise's variance that passes the filter; 1 / it is the number of filtered samples per
/// independent one (about 22 for 10 Hz at 500 Hz). Not real-time: call at construction.
inline double butterworth_noise_gain(double cutoff_Hz, double period_s) {
  Butterworth2<1> filter(cutoff_Hz, period_s);
  filter.reset(Eigen::Matrix<double, 1, 1>::Zero());
  double sum = 0.0;
  Eigen::Matrix<double, 1, 1> x = Eigen::Matrix<double, 1, 1>::Ones();
  // Until the response has decayed: 50 time constants of the cut-off, at least 1000 samples.
  const int samples = std::max(1000, static_cast<int>(50.0 / (cutoff_Hz * period_s)));
  for (int k = 0; k < samples; ++k) {
    const double h = filter.update(x)[0];
    sum += h * h;
    x.setZero();
  }
  return sum;
}

}  // namespace wabench::controller
