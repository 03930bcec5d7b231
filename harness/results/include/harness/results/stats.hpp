#pragma once
/// Summary statistics of a metric over trials, and Welch's comparison of two samples.
/// Quantiles of Student's t come from Boost.Math.

#include <vector>

namespace wabench::harness {

/// Statistics of the finite values of a sample (NaN and inf are missing values, not counted).
struct Summary {
  int count = 0;    ///< finite values
  int missing = 0;  ///< NaN or inf values left out
  double mean = 0.0;
  double std = 0.0;  ///< sample standard deviation (n - 1); 0 for one value
  double median = 0.0;
  double p95 = 0.0;  ///< 95th percentile, linear interpolation between order statistics
  double min = 0.0;
  double max = 0.0;
  double ci95_low = 0.0;   ///< 95 % confidence interval of the mean (Student t, n - 1 dof);
  double ci95_high = 0.0;  ///< equal to the mean for one value
};

/// Summarizes values; all fields NaN except count/missing when no value is finite.
Summary summarize(const std::vector<double>& values);

/// Quantile q in [0, 1] of sorted finite values, linear interpolation (type 7).
double quantile_sorted(const std::vector<double>& sorted, double q);

/// Welch's unequal-variance t test of mean(b) - mean(a).
struct WelchResult {
  double difference = 0.0;  ///< mean(b) - mean(a)
  double ci95_low = 0.0;    ///< 95 % interval of the difference
  double ci95_high = 0.0;
  double t = 0.0;
  double dof = 0.0;      ///< Welch-Satterthwaite degrees of freedom
  double p_value = 1.0;  ///< two-sided
  bool valid = false;    ///< both samples have at least two finite values
};

WelchResult welch_test(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace wabench::harness
