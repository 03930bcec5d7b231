// The local-level model's maximum-likelihood fit: white noise plus a random walk, one Kalman
// filter pass per drift candidate (fit_white_and_random_walk), and the reading's resolution
// (detect_quantum).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "harness/noise/sensor_noise.hpp"
#include "noise_fit_detail.hpp"

namespace wabench::harness {

double detail::median_step(const std::vector<double>& t, std::size_t begin, std::size_t end) {
  std::vector<double> d;
  d.reserve(end - begin);
  for (std::size_t k = begin + 1; k < end; ++k) d.push_back(t[k] - t[k - 1]);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

namespace {

using detail::median_step;

// ---- the local-level likelihood --------------------------------------------------------------

// Half the 0.95 quantile of chi^2 with one degree of freedom: the profile log-likelihood drop
// that bounds a 95 % interval.
constexpr double kHalfChi2_95 = 1.920729410347062;
// kappa = q^2 dt / sigma^2 is searched over 1e-15 .. 1e6 (ln), in half decades, plus 0. At
// 60000 samples the smallest kappa a stretch resolves is about 3 / n^2 ~ 1e-9; 1e6 is a random
// walk with no visible white noise.
constexpr double kLn10 = 2.302585092994046;
constexpr double kLogKappaMin = -15.0 * kLn10;
constexpr double kLogKappaMax = 6.0 * kLn10;
constexpr double kLogKappaStep = 0.5 * kLn10;

// The series the filter runs over: values relative to the first (the bias drops out anyway;
// this keeps the sums small) and the time steps in units of the median step.
struct Series {
  std::vector<double> y;
  std::vector<double> steps;  // steps[k - 1] = (t_k - t_{k-1}) / dt
};

// One Kalman filter pass at kappa, in units of sigma^2: L = sum log f_k and S = sum v_k^2 / f_k
// over the innovations v_k (k = 2..n) and their variances f_k / sigma^2. The level starts
// diffuse: after the first sample it is y_1 with variance sigma^2 (p = 1).
struct Pass {
  double sum_log_f = 0.0;
  double sum_sq = 0.0;
};

Pass filter(const Series& s, double kappa, std::vector<double>* residuals = nullptr) {
  Pass r;
  double level = s.y[0];
  double p = 1.0;
  double product = 1.0;  // of f, taken in logs now and then (f >= 1, so it only grows)
  for (std::size_t k = 1; k < s.y.size(); ++k) {
    const double p_pred = p + kappa * s.steps[k - 1];
    const double f = p_pred + 1.0;
    const double v = s.y[k] - level;
    const double gain = p_pred / f;
    level += gain * v;
    p = gain;  // p_pred - p_pred^2 / f
    r.sum_sq += v * v / f;
    product *= f;
    if (product > 1e100) {
      r.sum_log_f += std::log(product);
      product = 1.0;
    }
    if (residuals != nullptr) residuals->push_back(v / std::sqrt(f));
  }
  r.sum_log_f += std::log(product);
  return r;
}

// The log-likelihood with sigma^2 at its maximum S / m (m = n - 1 innovations), constants
// dropped.
double profile(const Pass& p, double m) {
  return -0.5 * (m * std::log(p.sum_sq / m) + p.sum_log_f);
}

// The profile log-likelihood of a series at ln kappa, with its series and sample count.
struct Profile {
  const Series& s;
  double m;
  double operator()(double lambda) const { return profile(filter(s, std::exp(lambda)), m); }
};

// The profile's maximum over ln kappa: a grid, then golden-section refinement around its best
// point; kappa 0 when the profile is highest there.
struct ProfileMaximum {
  std::vector<double> grid_l, grid_v;  // ln kappa on the grid, the profile there
  std::size_t last = 0;                // the grid's last index
  double at_zero = 0.0;                // the profile at kappa = 0
  double kappa = 0.0;
  double lambda_hat = kLogKappaMin;
  double max_l = 0.0;
};

ProfileMaximum maximize_profile(const Profile& at_log) {
  ProfileMaximum r;
  r.at_zero = profile(filter(at_log.s, 0.0), at_log.m);
  for (double lambda = kLogKappaMin; lambda <= kLogKappaMax + 1e-9; lambda += kLogKappaStep) {
    r.grid_l.push_back(lambda);
    r.grid_v.push_back(at_log(lambda));
  }
  const auto& grid_l = r.grid_l;
  const auto& grid_v = r.grid_v;
  r.last = grid_l.size() - 1;
  const std::size_t last = r.last;
  const std::size_t best =
      static_cast<std::size_t>(std::max_element(grid_v.begin(), grid_v.end()) - grid_v.begin());
  r.max_l = r.at_zero;
  if (!(best == 0 && r.at_zero >= grid_v[0])) {
    double a = grid_l[best == 0 ? 0 : best - 1];
    double b = grid_l[best == last ? last : best + 1];
    constexpr double kGolden = 0.6180339887498949;
    double c = b - kGolden * (b - a), d = a + kGolden * (b - a);
    double fc = at_log(c), fd = at_log(d);
    while (b - a > 1e-5) {
      if (fc > fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - kGolden * (b - a);
        fc = at_log(c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + kGolden * (b - a);
        fd = at_log(d);
      }
    }
    r.lambda_hat = 0.5 * (a + b);
    r.max_l = at_log(r.lambda_hat);
    if (grid_v[best] > r.max_l) {
      r.lambda_hat = grid_l[best];
      r.max_l = grid_v[best];
    }
    r.kappa = std::exp(r.lambda_hat);
  }
  return r;
}

// 95 % interval of the drift: where the profile stays within kHalfChi2_95 of its maximum.
// Bisects in ln kappa between a point inside (inner) and one outside (outer).
void drift_interval(const Profile& at_log, const ProfileMaximum& pm, double dt, NoiseFit& fit) {
  const Series& s = at_log.s;
  const double m = at_log.m;
  const auto& grid_l = pm.grid_l;
  const auto& grid_v = pm.grid_v;
  const std::size_t last = pm.last;
  const double kappa = pm.kappa;
  const double lambda_hat = pm.lambda_hat;
  const double threshold = pm.max_l - kHalfChi2_95;
  const auto crossing = [&](double inner, double outer) {
    for (int i = 0; i < 60 && std::abs(outer - inner) > 1e-4; ++i) {
      const double mid = 0.5 * (inner + outer);
      (at_log(mid) >= threshold ? inner : outer) = mid;
    }
    return 0.5 * (inner + outer);
  };
  const auto drift_at = [&](double lambda) {
    const double k = std::exp(lambda);
    return std::sqrt(k * filter(s, k).sum_sq / m / dt);
  };
  std::size_t hat = 0;  // the last grid point at or below lambda_hat
  while (hat < last && grid_l[hat + 1] <= lambda_hat) ++hat;
  if (kappa == 0.0 || pm.at_zero >= threshold) {
    fit.drift_low95 = 0.0;  // zero drift is inside: not resolved
  } else {
    std::size_t i = hat;  // down to the first grid point outside
    while (i > 0 && grid_v[i] >= threshold) --i;
    if (grid_v[i] >= threshold) {  // outside only between 0 and the grid's first point
      fit.drift_low95 = drift_at(grid_l[0]);
    } else {
      fit.drift_low95 = drift_at(crossing(i < hat ? grid_l[i + 1] : lambda_hat, grid_l[i]));
    }
    fit.drift_resolved = true;
  }
  std::size_t i = kappa == 0.0 ? 0 : hat + 1;  // up to the first grid point outside
  while (i <= last && grid_v[i] >= threshold) ++i;
  if (i > last) {
    fit.drift_high95 = drift_at(grid_l[last]);  // a random walk without visible white noise
  } else if (kappa == 0.0 && i == 0) {
    fit.drift_high95 = drift_at(grid_l[0]);
  } else {
    const bool above_hat = kappa == 0.0 ? true : i - 1 > hat;
    fit.drift_high95 = drift_at(crossing(above_hat ? grid_l[i - 1] : lambda_hat, grid_l[i]));
  }
}

// Var[ln sigma^2] from the observed information in (u = ln sigma^2, ln kappa); at kappa = 0
// only u is free: Var[u] = 2 / m.
double log_variance_variance(const Series& s, double m, const ProfileMaximum& pm,
                             const Pass& at_hat) {
  double var_u = 2.0 / m;
  if (pm.kappa > 0.0) {
    constexpr double h = 0.05;
    const Pass lo = filter(s, std::exp(pm.lambda_hat - h));
    const Pass hi = filter(s, std::exp(pm.lambda_hat + h));
    const double s0 = at_hat.sum_sq;
    const double ds = (hi.sum_sq - lo.sum_sq) / (2.0 * h);
    const double d2s = (hi.sum_sq - 2.0 * s0 + lo.sum_sq) / (h * h);
    const double d2l = (hi.sum_log_f - 2.0 * at_hat.sum_log_f + lo.sum_log_f) / (h * h);
    const double i_uu = 0.5 * m;
    const double i_ul = -0.5 * m * ds / s0;
    const double i_ll = 0.5 * (d2l + m * d2s / s0);
    const double det = i_uu * i_ll - i_ul * i_ul;
    if (det > 0.0 && i_ll > 0.0) var_u = i_ll / det;
  }
  return var_u;
}

// Model checks on the standardized innovations: the largest and the lag-1 autocorrelation.
void check_innovations(const Series& s, double kappa, std::size_t n, NoiseFit& fit) {
  std::vector<double> z;
  z.reserve(n - 1);
  filter(s, kappa, &z);
  const double scale = 1.0 / fit.white_std;
  double sum = 0.0;
  for (auto& v : z) {
    v *= scale;
    sum += v;
    if (std::abs(v) > fit.max_residual) {
      fit.max_residual = std::abs(v);
      fit.max_residual_index = static_cast<std::size_t>(&v - z.data()) + 1;
    }
  }
  const double mean = sum / static_cast<double>(z.size());
  double c0 = 0.0, c1 = 0.0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    c0 += (z[k] - mean) * (z[k] - mean);
    if (k > 0) c1 += (z[k] - mean) * (z[k - 1] - mean);
  }
  fit.residual_lag1 = c0 > 0.0 ? c1 / c0 : 0.0;
}

}  // namespace

NoiseFit fit_white_and_random_walk(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = y.size();
  if (t.size() != n || n < 3)
    throw std::invalid_argument("fit_white_and_random_walk: expected t and y of one length >= 3");
  for (std::size_t k = 1; k < n; ++k) {
    if (!(t[k] > t[k - 1]))
      throw std::invalid_argument("fit_white_and_random_walk: expected increasing times");
  }
  NoiseFit fit;
  fit.sample_period_s = median_step(t, 0, n);
  if (std::all_of(y.begin(), y.end(), [&](double v) { return v == y[0]; })) {
    fit.constant = true;
    return fit;
  }
  const double dt = fit.sample_period_s;
  Series s;
  s.y.reserve(n);
  s.steps.reserve(n - 1);
  for (std::size_t k = 0; k < n; ++k) s.y.push_back(y[k] - y[0]);
  for (std::size_t k = 1; k < n; ++k) s.steps.push_back((t[k] - t[k - 1]) / dt);
  const double m = static_cast<double>(n - 1);
  const Profile at_log{s, m};

  const ProfileMaximum pm = maximize_profile(at_log);
  const Pass at_hat = filter(s, pm.kappa);
  const double sigma2 = at_hat.sum_sq / m;
  fit.white_std = std::sqrt(sigma2);
  fit.drift = std::sqrt(pm.kappa * sigma2 / dt);
  drift_interval(at_log, pm, dt, fit);
  fit.white_std_se = 0.5 * fit.white_std * std::sqrt(log_variance_variance(s, m, pm, at_hat));
  check_innovations(s, pm.kappa, n, fit);
  return fit;
}

double detect_quantum(const std::vector<double>& y) {
  std::vector<double> u(y);
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  if (u.size() < 2) return 0.0;
  const double range = u.back() - u.front();
  // Approximate greatest common divisor of the gaps (Euclid, remainders within tol of zero or
  // of the divisor counted as zero); a step far finer than the spread means no grid.
  const double tol = 1e-9 * std::max({1.0, std::abs(u.front()), std::abs(u.back())});
  double step = 0.0;
  for (std::size_t i = 1; i < u.size(); ++i) {
    double a = step, b = u[i] - u[i - 1];
    if (a < b) std::swap(a, b);
    while (b > tol) {
      double r = std::fmod(a, b);
      if (b - r <= tol) r = 0.0;
      a = b;
      b = r;
    }
    step = a;
    if (step < range * 1e-9) return 0.0;
  }
  step = range / std::round(range / step);  // spread the rounding over the whole range
  for (const double v : u) {
    const double x = (v - u.front()) / step;
    if (std::abs(x - std::round(x)) > 1e-3) return 0.0;
  }
  return step;
}

}  // namespace wabench::harness
