#include "harness/noise/sensor_noise.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "controller/number_text.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness {
namespace {

using controller::number_text;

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

double median_step(const std::vector<double>& t, std::size_t begin, std::size_t end) {
  std::vector<double> d;
  d.reserve(end - begin);
  for (std::size_t k = begin + 1; k < end; ++k) d.push_back(t[k] - t[k - 1]);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// ---- text ------------------------------------------------------------------------------------

// v to `digits` significant digits, as the shortest text of that double ("0.0987").
double round_significant(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return std::strtod(buf, nullptr);
}

// v to `digits` significant digits, fixed point from 1e-4 up ("0.0005", not "5e-04").
std::string short_text(double v, int digits = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// A trace time: four decimals, trailing zeros dropped ("8.436", not "8.435999999999487").
std::string time_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", t);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

const char* const kNames[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
const char* const kWrenchColumns[6] = {"ft_raw_fx_N",  "ft_raw_fy_N",  "ft_raw_fz_N",
                                       "ft_raw_tx_Nm", "ft_raw_ty_Nm", "ft_raw_tz_Nm"};
const char* const kSpeedColumns[6] = {"tcp_speed_vx_m_per_s",   "tcp_speed_vy_m_per_s",
                                      "tcp_speed_vz_m_per_s",   "tcp_speed_wx_rad_per_s",
                                      "tcp_speed_wy_rad_per_s", "tcp_speed_wz_rad_per_s"};

// ---- reading ---------------------------------------------------------------------------------

// Splits a line into views of its fields; a line with quotes goes through the CSV splitter
// (into `quoted`, which the views then point into).
void split_fields(const std::string& line, std::vector<std::string>& quoted,
                  std::vector<std::string_view>& fields) {
  fields.clear();
  if (line.find('"') != std::string::npos) {
    quoted = trace::split_csv_line(line);
    for (const auto& f : quoted) fields.emplace_back(f);
    return;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string::npos) {
      fields.emplace_back(line.data() + start, line.size() - start);
      return;
    }
    fields.emplace_back(line.data() + start, comma - start);
    start = comma + 1;
  }
}

double parse_cell(std::string_view text, const std::string& path, long line_number,
                  const std::string& column) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v) || text.empty()) {
    const std::string got = text.empty() ? "an empty cell" : "'" + std::string(text) + "'";
    throw std::invalid_argument(path + " line " + std::to_string(line_number) + ", column " +
                                column + ": got " + got + ", expected a finite number");
  }
  return v;
}

// ---- stretches -------------------------------------------------------------------------------

struct Run {
  std::size_t begin = 0, end = 0;  // [begin, end) sample indices
};

std::string span_text(const std::vector<double>& t, const Run& r) {
  return time_text(t[r.begin]) + "-" + time_text(t[r.end - 1]) + " s";
}

}  // namespace

// ---- fit -------------------------------------------------------------------------------------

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
  const auto at_log = [&](double lambda) { return profile(filter(s, std::exp(lambda)), m); };

  // Grid, then golden-section refinement around its best point.
  const double at_zero = profile(filter(s, 0.0), m);
  std::vector<double> grid_l, grid_v;
  for (double lambda = kLogKappaMin; lambda <= kLogKappaMax + 1e-9; lambda += kLogKappaStep) {
    grid_l.push_back(lambda);
    grid_v.push_back(at_log(lambda));
  }
  const std::size_t last = grid_l.size() - 1;
  const std::size_t best =
      static_cast<std::size_t>(std::max_element(grid_v.begin(), grid_v.end()) - grid_v.begin());
  double kappa = 0.0;
  double lambda_hat = kLogKappaMin;
  double max_l = at_zero;
  if (!(best == 0 && at_zero >= grid_v[0])) {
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
    lambda_hat = 0.5 * (a + b);
    max_l = at_log(lambda_hat);
    if (grid_v[best] > max_l) {
      lambda_hat = grid_l[best];
      max_l = grid_v[best];
    }
    kappa = std::exp(lambda_hat);
  }
  const Pass at_hat = filter(s, kappa);
  const double sigma2 = at_hat.sum_sq / m;
  fit.white_std = std::sqrt(sigma2);
  fit.drift = std::sqrt(kappa * sigma2 / dt);

  // 95 % interval of kappa: where the profile stays within kHalfChi2_95 of its maximum. Bisect
  // in ln kappa between a point inside (inner) and one outside (outer).
  const double threshold = max_l - kHalfChi2_95;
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
  if (kappa == 0.0 || at_zero >= threshold) {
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

  // Standard error of sigma from the observed information in (u = ln sigma^2, ln kappa); at
  // kappa = 0 only u is free: Var[u] = 2 / m.
  double var_u = 2.0 / m;
  if (kappa > 0.0) {
    constexpr double h = 0.05;
    const Pass lo = filter(s, std::exp(lambda_hat - h));
    const Pass hi = filter(s, std::exp(lambda_hat + h));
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
  fit.white_std_se = 0.5 * fit.white_std * std::sqrt(var_u);

  // Model checks on the standardized innovations.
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

// ---- trace -----------------------------------------------------------------------------------

NoiseTrace read_noise_trace(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read " + path + ": " + std::strerror(errno));
  NoiseTrace trace;
  trace.path = path;
  std::string line;
  const auto strip_cr = [](std::string& s) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
  };
  if (!std::getline(in, line))
    throw std::invalid_argument(path + " is empty: expected a trace CSV (results/README.md)");
  strip_cr(line);
  const std::vector<std::string> header = trace::split_csv_line(line);
  const auto find = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? header.size() : static_cast<std::size_t>(it - header.begin());
  };
  std::vector<std::string> names{"time_s"};
  for (const char* c : kWrenchColumns) names.emplace_back(c);
  for (const char* c : kSpeedColumns) names.emplace_back(c);
  std::vector<std::size_t> index;
  std::string missing;
  for (const auto& name : names) {
    index.push_back(find(name));
    if (index.back() == header.size()) missing += (missing.empty() ? "" : ", ") + name;
  }
  if (!missing.empty())
    throw std::invalid_argument(path + ": missing columns " + missing +
                                " (expected a wabench trace: time_s, ft_raw_*, tcp_speed_*; "
                                "results/README.md)");
  const std::size_t gripper = find("gripper_moving");
  const bool has_gripper = gripper != header.size();

  std::vector<std::string> quoted;
  std::vector<std::string_view> fields;
  long line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (in.eof()) {  // no newline: a write torn by a kill
      ++trace.dropped_rows;
      break;
    }
    strip_cr(line);
    split_fields(line, quoted, fields);
    if (fields.size() != header.size()) {
      ++trace.dropped_rows;
      continue;
    }
    const double t = parse_cell(fields[index[0]], path, line_number, names[0]);
    if (!trace.time_s.empty() && t < trace.time_s.back())
      throw std::invalid_argument(path + " line " + std::to_string(line_number) + ": time_s " +
                                  number_text(t) + " goes back (the row before has " +
                                  number_text(trace.time_s.back()) +
                                  "): expected time_s not to decrease");
    if (!trace.time_s.empty() && t == trace.time_s.back()) {
      // The runner's controller clock, held until the robot program runs: the last of the held
      // rows is the one the clock runs on from.
      ++trace.held_rows;
      trace.time_s.pop_back();
      for (std::size_t i = 0; i < 6; ++i) {
        trace.wrench[i].pop_back();
        trace.tcp_speed[i].pop_back();
      }
      if (has_gripper) trace.gripper_moving.pop_back();
    }
    trace.time_s.push_back(t);
    for (std::size_t i = 0; i < 6; ++i) {
      trace.wrench[i].push_back(parse_cell(fields[index[1 + i]], path, line_number, names[1 + i]));
      trace.tcp_speed[i].push_back(
          parse_cell(fields[index[7 + i]], path, line_number, names[7 + i]));
    }
    if (has_gripper)
      trace.gripper_moving.push_back(
          parse_cell(fields[gripper], path, line_number, "gripper_moving"));
  }
  if (trace.time_s.empty())
    throw std::invalid_argument(path + " has no rows: expected a trace with a still stretch");
  return trace;
}

// ---- estimate --------------------------------------------------------------------------------

SensorNoiseReport estimate_sensor_noise(const NoiseTrace& trace,
                                        const SensorNoiseOptions& options) {
  const auto& t = trace.time_s;
  const std::size_t n = t.size();
  const std::string& path = trace.path;
  if (n == 0) throw std::invalid_argument(path + " has no rows");
  const double trace_dt = median_step(t, 0, n);
  const bool has_gripper = trace.gripper_moving.size() == n;

  // What "still" means here, and which samples are.
  const std::string still_rule = "TCP speed <= " + number_text(options.still_speed_m_per_s) +
                                 " m/s and <= " + number_text(options.still_rate_rad_per_s) +
                                 " rad/s" + (has_gripper ? ", gripper not moving" : "");
  const auto speed = [&](std::size_t k) {
    return std::hypot(trace.tcp_speed[0][k], trace.tcp_speed[1][k], trace.tcp_speed[2][k]);
  };
  const auto rate = [&](std::size_t k) {
    return std::hypot(trace.tcp_speed[3][k], trace.tcp_speed[4][k], trace.tcp_speed[5][k]);
  };
  const auto gripper_moving = [&](std::size_t k) {
    return has_gripper && trace.gripper_moving[k] != 0.0;
  };
  const auto still = [&](std::size_t k) {
    return speed(k) <= options.still_speed_m_per_s && rate(k) <= options.still_rate_rad_per_s &&
           !gripper_moving(k);
  };
  std::vector<Run> runs;
  for (std::size_t k = 0; k < n; ++k) {
    if (!still(k)) continue;
    if (runs.empty() || runs.back().end != k) runs.push_back({k, k});
    runs.back().end = k + 1;
  }
  const auto duration = [&](const Run& r) { return t[r.end - 1] - t[r.begin]; };
  std::stable_sort(runs.begin(), runs.end(),
                   [&](const Run& a, const Run& b) { return duration(a) > duration(b); });
  const auto still_list = [&]() {
    if (runs.empty()) return std::string("the arm is never still in the trace");
    std::string list = "still stretches, longest first: ";
    for (std::size_t i = 0; i < std::min<std::size_t>(runs.size(), 3); ++i)
      list += (i > 0 ? ", " : "") + span_text(t, runs[i]);
    return list;
  };
  const double period = trace_dt > 0.0 ? trace_dt : 0.002;
  const std::string needed = "estimating the noise needs at least " +
                             std::to_string(options.min_samples) + " samples (" +
                             short_text(static_cast<double>(options.min_samples) * period) +
                             " s at " + short_text(1.0 / period) + " Hz)";

  SensorNoiseReport report;
  report.trace = path;
  Run used;
  if (!options.from_s && !options.to_s) {
    if (runs.empty())
      throw std::invalid_argument(path + ": the arm is never still (" + still_rule +
                                  "); record a still stretch with the arm stopped, or give "
                                  "--from/--to");
    const Run& longest = runs.front();
    used = longest;
    const double trim = options.edge_trim_s - 1e-3 * period;  // a sample at the mark stays
    while (used.begin < used.end && t[used.begin] < t[longest.begin] + trim) ++used.begin;
    while (used.end > used.begin && t[used.end - 1] > t[longest.end - 1] - trim) --used.end;
    const std::size_t count = used.end - used.begin;
    if (count < options.min_samples)
      throw std::invalid_argument(
          path + ": the longest still stretch is " + span_text(t, longest) + " (" +
          std::to_string(longest.end - longest.begin) + " samples; " + still_rule + "), " +
          std::to_string(count) + " after trimming " + number_text(options.edge_trim_s) +
          " s at each end; " + needed +
          " after the trim: record the sensor with the arm still for longer (a minute or more "
          "also resolves the drift), or give --from/--to");
    report.stretch = "the longest still stretch (" + span_text(t, longest) + "; " + still_rule +
                     "), " + number_text(options.edge_trim_s) + " s trimmed at each end";
  } else {
    const double from = options.from_s.value_or(t.front());
    const double to = options.to_s.value_or(t.back());
    const std::string range_text = "the trace " + path + " spans time_s " + time_text(t.front()) +
                                   " to " + time_text(t.back()) + " s";
    // One sample period of slack: --from 0 with the first row at one period is fine.
    const double tolerance = 1.5 * trace_dt;
    if (!std::isfinite(from) || !std::isfinite(to))
      throw std::invalid_argument(std::string(std::isfinite(from) ? "--to " : "--from ") +
                                  number_text(std::isfinite(from) ? to : from) +
                                  ": expected a finite time_s [s]");
    if (options.from_s && options.to_s && !(from < to))
      throw std::invalid_argument("--from " + number_text(from) + " is not below --to " +
                                  number_text(to) + ": expected a stretch from < to");
    if (options.from_s && (from < t.front() - tolerance || from >= t.back()))
      throw std::invalid_argument("--from " + number_text(from) + ": outside the trace (" +
                                  range_text + ")");
    if (options.to_s && (to > t.back() + tolerance || to <= t.front()))
      throw std::invalid_argument("--to " + number_text(to) + ": outside the trace (" + range_text +
                                  ")");
    used.begin = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), from) - t.begin());
    used.end = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), to) - t.begin());
    if (used.end < used.begin) used.end = used.begin;
    const std::string given = "--from " + number_text(from) + " --to " + number_text(to);
    const std::size_t count = used.end - used.begin;
    if (count < options.min_samples)
      throw std::invalid_argument(path + ": " + given + " holds " + std::to_string(count) +
                                  " samples; " + needed + ": widen the stretch (" + still_list() +
                                  ")");
    for (std::size_t k = used.begin; k < used.end; ++k) {
      if (still(k)) continue;
      std::string what;
      if (gripper_moving(k))
        what = "the gripper moves";
      else if (speed(k) > options.still_speed_m_per_s)
        what = "the TCP moves at " + short_text(speed(k)) + " m/s";
      else
        what = "the TCP turns at " + short_text(rate(k)) + " rad/s";
      throw std::invalid_argument(path + ": the arm is not still in " + given + ": " + what +
                                  " at time_s " + time_text(t[k]) + " s (still: " + still_rule +
                                  "; --still-speed / --still-rate set the limits); " +
                                  still_list());
    }
    report.stretch = "given by --from " + short_text(from, 6) + " --to " + short_text(to, 6) +
                     " (" + still_rule + " throughout)";
  }

  report.from_s = t[used.begin];
  report.to_s = t[used.end - 1];
  report.samples = used.end - used.begin;
  const std::vector<double> ts(t.begin() + static_cast<std::ptrdiff_t>(used.begin),
                               t.begin() + static_cast<std::ptrdiff_t>(used.end));
  report.sample_period_s = median_step(ts, 0, ts.size());
  if (trace.held_rows > 0)
    report.warnings.push_back("skipped " + std::to_string(trace.held_rows) +
                              " rows whose time_s the next row repeats (the UR5e runner holds "
                              "the controller's clock until the robot program runs)");
  if (trace.dropped_rows > 0)
    report.warnings.push_back(std::to_string(trace.dropped_rows) +
                              " rows of the trace were dropped (a torn last line or a wrong "
                              "field count)");
  std::size_t gaps = 0;
  for (std::size_t k = 1; k < ts.size(); ++k)
    if (ts[k] - ts[k - 1] > 1.5 * report.sample_period_s) ++gaps;
  if (gaps > 0)
    report.warnings.push_back(std::to_string(gaps) +
                              " gaps longer than 1.5 sample periods in the stretch (missed "
                              "samples?); the fit uses the actual time steps");

  const double residual_lag1_limit = std::max(0.1, 4.0 / std::sqrt(static_cast<double>(ts.size())));
  for (std::size_t i = 0; i < 6; ++i) {
    ComponentNoise& c = report.components[i];
    c.name = kNames[i];
    c.unit = i < 3 ? "N" : "N m";
    const std::vector<double> y(trace.wrench[i].begin() + static_cast<std::ptrdiff_t>(used.begin),
                                trace.wrench[i].begin() + static_cast<std::ptrdiff_t>(used.end));
    c.fit = fit_white_and_random_walk(ts, y);
    c.quantum = detect_quantum(y);
    c.white_std = c.fit.white_std;
    if (c.quantum > 0.0 && !c.fit.constant) {
      // Resolved: at least three levels and a std of half a step or more; below that, the
      // readings toggle between two levels at most, which noise up to about half a step does.
      std::vector<double> levels(y);
      std::sort(levels.begin(), levels.end());
      const auto distinct = std::unique(levels.begin(), levels.end()) - levels.begin();
      if (distinct >= 3 && c.fit.white_std >= 0.5 * c.quantum) {
        // Rounding adds uniform noise of variance quantum^2 / 12 (Sheppard).
        c.white_std = std::sqrt(
            std::max(0.0, c.fit.white_std * c.fit.white_std - c.quantum * c.quantum / 12.0));
      } else {
        c.white_std = 0.5 * c.quantum;
        c.white_resolved = false;
      }
    }
    // The model checks hold for noise above the resolution only (readings toggling between
    // two levels are not Gaussian).
    if (c.fit.constant || !c.white_resolved) continue;
    if (std::abs(c.fit.residual_lag1) > residual_lag1_limit)
      report.warnings.push_back(
          c.name + ": successive residuals correlate (lag-1 " + short_text(c.fit.residual_lag1, 2) +
          "): the noise is not white (a filter in the sensor?); the std per sample stands, the "
          "drift may be overstated");
    if (c.fit.max_residual > 6.0)
      report.warnings.push_back(
          c.name + ": a jump of " + short_text(c.fit.max_residual, 2) + " sigma at time_s " +
          time_text(ts[c.fit.max_residual_index]) +
          " s: the wrench changed there (contact, the gripper, start-up?), so " + c.name +
          "'s numbers do not describe the sensor; choose a stretch without it");
  }

  const auto rms = [&](std::size_t first, bool drift, const std::string& key) {
    SensorConfigValue v;
    v.key = key;
    double sum = 0.0;
    for (std::size_t i = first; i < first + 3; ++i) {
      const ComponentNoise& c = report.components[i];
      double x = 0.0;
      if (c.fit.constant) {
        x = 0.0;
      } else if (drift) {
        x = c.fit.drift_resolved ? c.fit.drift : c.fit.drift_high95;
        v.upper_bound = v.upper_bound || !c.fit.drift_resolved;
      } else {
        x = c.white_std;
        v.upper_bound = v.upper_bound || !c.white_resolved;
      }
      sum += x * x;
    }
    v.value = round_significant(std::sqrt(sum / 3.0), 3);
    return v;
  };
  report.config = {rms(0, false, "controller.sensor.force_noise_std_N"),
                   rms(3, false, "controller.sensor.torque_noise_std_Nm"),
                   rms(0, true, "controller.sensor.force_drift_N_per_sqrt_s"),
                   rms(3, true, "controller.sensor.torque_drift_Nm_per_sqrt_s")};
  return report;
}

nlohmann::json config_snippet(const SensorNoiseReport& report) {
  nlohmann::json sensor = nlohmann::json::object();
  for (const auto& v : report.config) {
    const std::string name = v.key.substr(v.key.rfind('.') + 1);
    sensor[name] = v.value;
  }
  return {{"controller", {{"sensor", sensor}}}};
}

std::string format_report(const SensorNoiseReport& r) {
  std::string out = r.trace + ": " + time_text(r.from_s) + "-" + time_text(r.to_s) + " s, " +
                    std::to_string(r.samples) + " samples at " +
                    short_text(1.0 / r.sample_period_s, 4) + " Hz: " + r.stretch + "\n";
  const std::size_t w0 = 11, w1 = 34, w2 = 52;
  out += pad("component", w0) + pad("white noise, std per sample", w1) +
         pad("drift (random-walk rate), 95 % interval", w2) + "resolution\n";
  for (const auto& c : r.components) {
    const std::string drift_unit = c.unit + "/sqrt(s)";
    std::string white, drift;
    if (c.fit.constant) {
      white = "0 (constant reading)";
      drift = "0 (constant reading)";
    } else {
      if (c.white_resolved) {
        const double rel = c.white_std > 0.0 ? 100.0 * c.fit.white_std_se / c.fit.white_std : 0.0;
        white = short_text(c.white_std, 4) + " " + c.unit + " +- " + short_text(rel, 2) + " %";
      } else {
        white = "< " + short_text(c.white_std) + " " + c.unit + " (below the resolution)";
      }
      if (c.fit.drift_resolved) {
        drift = short_text(c.fit.drift) + " " + drift_unit + " [" + short_text(c.fit.drift_low95) +
                ", " + short_text(c.fit.drift_high95) + "]";
      } else {
        drift = "< " + short_text(c.fit.drift_high95) + " " + drift_unit + " (not resolved)";
      }
    }
    const std::string resolution = c.quantum > 0.0 ? short_text(c.quantum) + " " + c.unit : "-";
    out += pad(c.name, w0) + pad(white, w1) + pad(drift, w2) + resolution + "\n";
  }
  out +=
      "white noise: maximum likelihood, +- one standard error, the resolution's rounding "
      "removed; drift: 95 % profile-likelihood interval, '< bound' where it includes zero (a "
      "longer still stretch lowers the bound)\n";
  for (const auto& w : r.warnings) out += "warning: " + w + "\n";
  out += "controller config (rms over the three axes of each kind):\n";
  for (std::size_t i = 0; i < r.config.size(); ++i) {
    const auto& v = r.config[i];
    out += "  " + v.key + " = " + number_text(v.value);
    if (v.upper_bound) {
      std::string axes;
      for (std::size_t j = i % 2 == 0 ? 0 : 3, k = 0; k < 3; ++j, ++k) {
        const auto& c = r.components[j];
        const bool bound = i < 2 ? !c.white_resolved : !c.fit.drift_resolved && !c.fit.constant;
        if (bound) axes += (axes.empty() ? "" : ", ") + c.name;
      }
      out += " (an upper bound: " + axes + (i < 2 ? " below the resolution)" : " not resolved)");
    }
    out += "\n";
  }
  out += "paste into your config:\n" + config_snippet(r).dump(2) + "\n";
  return out;
}

}  // namespace wabench::harness
