#include "controller/mass_estimator.hpp"

#include <cmath>

namespace wabench::controller {

void MassEstimator::reset() {
  count_ = 0;
  mean_ = m2_ = num_ = den_ = 0.0;
}

bool MassEstimator::add(const Vec3& f_base, const Vec3& s_base) {
  double per_sample = 0.0;
  const double min_s = params_.min_specific_force_m_per_s2;
  if (params_.method == MassMethod::kZAxis) {
    if (!(std::abs(s_base.z()) >= min_s)) return false;
    per_sample = -f_base.z() / s_base.z();
  } else {
    const double s2 = s_base.squaredNorm();
    if (!(s2 >= min_s * min_s)) return false;
    per_sample = -f_base.dot(s_base) / s2;
    num_ += -f_base.dot(s_base);
    den_ += s2;
  }
  ++count_;
  const double delta = per_sample - mean_;
  mean_ += delta / count_;
  m2_ += delta * (per_sample - mean_);
  return true;
}

MassEstimate MassEstimator::estimate() const {
  MassEstimate e;
  e.samples = count_;
  e.valid = count_ > 0;
  if (!e.valid) return e;
  e.mass_kg = (params_.method == MassMethod::kZAxis) ? mean_ : num_ / den_;
  e.spread_kg = count_ > 1 ? std::sqrt(m2_ / (count_ - 1)) : 0.0;
  return e;
}

}  // namespace wabench::controller
