#pragma once

#include "controller/math.hpp"
#include "controller/params.hpp"

namespace wabench::controller {

struct MassEstimate {
  double mass_kg = 0.0;    ///< estimate [kg]
  double spread_kg = 0.0;  ///< standard deviation of the per-sample estimates [kg]
  int samples = 0;         ///< samples used
  bool valid = false;      ///< at least one sample was usable
};

/// Payload mass, eq. 8, from the conditioned force f (payload on robot, base axes) and the
/// specific force s = a - g. In this project's wrench convention f = -m s, so eq. 8 reads
/// m = -f_z / s_z (z form) and its least-squares form over all axes is
/// m = -sum(f . s) / sum(|s|^2). Samples with |s_z| (z form) or |s| (least squares) below the
/// threshold are skipped. O(1) memory; real-time safe.
class MassEstimator {
 public:
  explicit MassEstimator(const MassParams& params) : params_(params) {}

  void reset();
  /// Adds one sample; returns true if it was used.
  bool add(const Vec3& f_base, const Vec3& specific_force_base);
  MassEstimate estimate() const;

 private:
  MassParams params_;
  int count_ = 0;
  double mean_ = 0.0;  // Welford over per-sample estimates (z form: eq. 8 per sample)
  double m2_ = 0.0;
  double num_ = 0.0;  // least squares: -sum f.s
  double den_ = 0.0;  //                 sum |s|^2
};

}  // namespace wabench::controller
