#include "harness/results/stats.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace wabench::harness {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> finite_values(const std::vector<double>& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (const double v : values)
    if (std::isfinite(v)) out.push_back(v);
  return out;
}

double t_quantile(double dof, double p) {
  return boost::math::quantile(boost::math::students_t(dof), p);
}

void mean_var(const std::vector<double>& v, double& mean, double& var) {
  mean = 0.0;
  for (const double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  var = 0.0;
  for (const double x : v) var += (x - mean) * (x - mean);
  var = v.size() > 1 ? var / static_cast<double>(v.size() - 1) : 0.0;
}

}  // namespace

double quantile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

Summary summarize(const std::vector<double>& values) {
  Summary s;
  std::vector<double> v = finite_values(values);
  s.count = static_cast<int>(v.size());
  s.missing = static_cast<int>(values.size() - v.size());
  if (v.empty()) {
    s.mean = s.std = s.median = s.p95 = s.min = s.max = s.ci95_low = s.ci95_high = kNaN;
    return s;
  }
  double var = 0.0;
  mean_var(v, s.mean, var);
  s.std = std::sqrt(var);
  std::sort(v.begin(), v.end());
  s.median = quantile_sorted(v, 0.5);
  s.p95 = quantile_sorted(v, 0.95);
  s.min = v.front();
  s.max = v.back();
  if (v.size() > 1) {
    const double half =
        t_quantile(static_cast<double>(v.size() - 1), 0.975) * s.std / std::sqrt(v.size());
    s.ci95_low = s.mean - half;
    s.ci95_high = s.mean + half;
  } else {
    s.ci95_low = s.ci95_high = s.mean;
  }
  return s;
}

WelchResult welch_test(const std::vector<double>& a_in, const std::vector<double>& b_in) {
  WelchResult r;
  const std::vector<double> a = finite_values(a_in);
  const std::vector<double> b = finite_values(b_in);
  if (a.size() < 2 || b.size() < 2) return r;
  double ma, va, mb, vb;
  mean_var(a, ma, va);
  mean_var(b, mb, vb);
  const double sa = va / static_cast<double>(a.size());
  const double sb = vb / static_cast<double>(b.size());
  const double se = std::sqrt(sa + sb);
  r.difference = mb - ma;
  r.valid = true;
  if (se == 0.0) {
    // Both samples constant: the difference is exact.
    r.ci95_low = r.ci95_high = r.difference;
    r.t = r.difference == 0.0 ? 0.0 : std::copysign(HUGE_VAL, r.difference);
    r.dof = static_cast<double>(a.size() + b.size() - 2);
    r.p_value = r.difference == 0.0 ? 1.0 : 0.0;
    return r;
  }
  r.dof =
      (sa + sb) * (sa + sb) /
      (sa * sa / static_cast<double>(a.size() - 1) + sb * sb / static_cast<double>(b.size() - 1));
  r.t = r.difference / se;
  const double half = t_quantile(r.dof, 0.975) * se;
  r.ci95_low = r.difference - half;
  r.ci95_high = r.difference + half;
  r.p_value = 2.0 * boost::math::cdf(
                        boost::math::complement(boost::math::students_t(r.dof), std::abs(r.t)));
  return r;
}

}  // namespace wabench::harness
