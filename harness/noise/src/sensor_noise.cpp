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
#include "controller/params.hpp"
#include "noise_fit_detail.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness {
namespace {

using controller::number_text;
using detail::median_step;

// ---- text ------------------------------------------------------------------------------------

// v to `digits` significant digits, as the shortest text of that double ("0.0987").
double round_significant(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  return std::strtod(controller::number_text_significant(v, digits).c_str(), nullptr);
}

// v to `digits` significant digits, fixed point from 1e-4 up ("0.0005", not "5e-04").
std::string short_text(double v, int digits = 3) {
  return controller::number_text_significant(v, digits);
}

// A trace time: four decimals, trailing zeros dropped ("8.436", not "8.435999999999487").
std::string time_text(double t) {
  std::string s = controller::number_text_fixed(t, 4);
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

namespace {

// What "still" means for a trace under the options, sample by sample.
struct Stillness {
  const NoiseTrace& trace;
  const SensorNoiseOptions& options;
  bool has_gripper;
  std::string rule;  // the rule as text, for messages

  Stillness(const NoiseTrace& trace_in, const SensorNoiseOptions& options_in)
      : trace(trace_in),
        options(options_in),
        has_gripper(trace_in.gripper_moving.size() == trace_in.time_s.size()),
        rule("TCP speed <= " + number_text(options_in.still_speed_m_per_s) +
             " m/s and <= " + number_text(options_in.still_rate_rad_per_s) + " rad/s" +
             (has_gripper ? ", gripper not moving" : "")) {}
  double speed(std::size_t k) const {
    return std::hypot(trace.tcp_speed[0][k], trace.tcp_speed[1][k], trace.tcp_speed[2][k]);
  }
  double rate(std::size_t k) const {
    return std::hypot(trace.tcp_speed[3][k], trace.tcp_speed[4][k], trace.tcp_speed[5][k]);
  }
  bool gripper_moving(std::size_t k) const { return has_gripper && trace.gripper_moving[k] != 0.0; }
  bool still(std::size_t k) const {
    return speed(k) <= options.still_speed_m_per_s && rate(k) <= options.still_rate_rad_per_s &&
           !gripper_moving(k);
  }
};

// The still stretches of the trace, longest first.
std::vector<Run> still_runs(const Stillness& stillness) {
  const auto& t = stillness.trace.time_s;
  std::vector<Run> runs;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!stillness.still(k)) continue;
    if (runs.empty() || runs.back().end != k) runs.push_back({k, k});
    runs.back().end = k + 1;
  }
  const auto duration = [&](const Run& r) { return t[r.end - 1] - t[r.begin]; };
  std::stable_sort(runs.begin(), runs.end(),
                   [&](const Run& a, const Run& b) { return duration(a) > duration(b); });
  return runs;
}

// What a stretch is checked against, and how a refusal says it.
struct StretchContext {
  const Stillness& stillness;
  const std::vector<Run>& runs;
  double period;       // the trace's sample period, 2 ms when it has none [s]
  double trace_dt;     // its median time step [s]
  std::string needed;  // the sample count needed, as text

  std::string still_list() const {
    const auto& t = stillness.trace.time_s;
    if (runs.empty()) return std::string("the arm is never still in the trace");
    std::string list = "still stretches, longest first: ";
    for (std::size_t i = 0; i < std::min<std::size_t>(runs.size(), 3); ++i)
      list += (i > 0 ? ", " : "") + span_text(t, runs[i]);
    return list;
  }
};

// The longest still stretch less options.edge_trim_s at each end; `stretch` says which.
Run longest_still_stretch(const StretchContext& c, std::string& stretch) {
  const auto& t = c.stillness.trace.time_s;
  const std::string& path = c.stillness.trace.path;
  const SensorNoiseOptions& options = c.stillness.options;
  if (c.runs.empty())
    throw std::invalid_argument(path + ": the arm is never still (" + c.stillness.rule +
                                "); record a still stretch with the arm stopped, or give "
                                "--from/--to");
  const Run& longest = c.runs.front();
  Run used = longest;
  const double trim = options.edge_trim_s - 1e-3 * c.period;  // a sample at the mark stays
  while (used.begin < used.end && t[used.begin] < t[longest.begin] + trim) ++used.begin;
  while (used.end > used.begin && t[used.end - 1] > t[longest.end - 1] - trim) --used.end;
  const std::size_t count = used.end - used.begin;
  if (count < options.min_samples)
    throw std::invalid_argument(
        path + ": the longest still stretch is " + span_text(t, longest) + " (" +
        std::to_string(longest.end - longest.begin) + " samples; " + c.stillness.rule + "), " +
        std::to_string(count) + " after trimming " + number_text(options.edge_trim_s) +
        " s at each end; " + c.needed +
        " after the trim: record the sensor with the arm still for longer (a minute or more "
        "also resolves the drift), or give --from/--to");
  stretch = "the longest still stretch (" + span_text(t, longest) + "; " + c.stillness.rule +
            "), " + number_text(options.edge_trim_s) + " s trimmed at each end";
  return used;
}

// The stretch --from/--to give, refused unless inside the trace, long enough and still
// throughout; `stretch` says which.
Run given_stretch(const StretchContext& c, std::string& stretch) {
  const Stillness& stillness = c.stillness;
  const auto& t = stillness.trace.time_s;
  const std::string& path = stillness.trace.path;
  const SensorNoiseOptions& options = stillness.options;
  const double from = options.from_s.value_or(t.front());
  const double to = options.to_s.value_or(t.back());
  const std::string range_text = "the trace " + path + " spans time_s " + time_text(t.front()) +
                                 " to " + time_text(t.back()) + " s";
  // One sample period of slack: --from 0 with the first row at one period is fine.
  const double tolerance = 1.5 * c.trace_dt;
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
  Run used;
  used.begin = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), from) - t.begin());
  used.end = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), to) - t.begin());
  if (used.end < used.begin) used.end = used.begin;
  const std::string given = "--from " + number_text(from) + " --to " + number_text(to);
  const std::size_t count = used.end - used.begin;
  if (count < options.min_samples)
    throw std::invalid_argument(path + ": " + given + " holds " + std::to_string(count) +
                                " samples; " + c.needed + ": widen the stretch (" + c.still_list() +
                                ")");
  for (std::size_t k = used.begin; k < used.end; ++k) {
    if (stillness.still(k)) continue;
    std::string what;
    if (stillness.gripper_moving(k))
      what = "the gripper moves";
    else if (stillness.speed(k) > options.still_speed_m_per_s)
      what = "the TCP moves at " + short_text(stillness.speed(k)) + " m/s";
    else
      what = "the TCP turns at " + short_text(stillness.rate(k)) + " rad/s";
    throw std::invalid_argument(path + ": the arm is not still in " + given + ": " + what +
                                " at time_s " + time_text(t[k]) + " s (still: " + stillness.rule +
                                "; --still-speed / --still-rate set the limits); " +
                                c.still_list());
  }
  stretch = "given by --from " + short_text(from, 6) + " --to " + short_text(to, 6) + " (" +
            stillness.rule + " throughout)";
  return used;
}

// Held and dropped rows of the trace, and gaps in the stretch's times ts.
void add_trace_warnings(const NoiseTrace& trace, const std::vector<double>& ts,
                        SensorNoiseReport& report) {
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
}

// Wrench component i over the stretch: the fit, the resolution and its rounding removed, and
// the model checks' warnings.
void fit_component(std::size_t i, const std::vector<double>& ts, const std::vector<double>& y,
                   double residual_lag1_limit, SensorNoiseReport& report) {
  ComponentNoise& c = report.components[i];
  c.name = kNames[i];
  c.unit = i < 3 ? "N" : "N m";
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
  if (c.fit.constant || !c.white_resolved) return;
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

// The rms over three components (from `first`) of the white noise or the drift, as a
// controller.sensor key's value.
SensorConfigValue rms_config_value(const SensorNoiseReport& report, std::size_t first, bool drift,
                                   const std::string& key) {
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
}

}  // namespace

SensorNoiseReport estimate_sensor_noise(const NoiseTrace& trace,
                                        const SensorNoiseOptions& options) {
  const auto& t = trace.time_s;
  const std::size_t n = t.size();
  const std::string& path = trace.path;
  if (n == 0) throw std::invalid_argument(path + " has no rows");
  const double trace_dt = median_step(t, 0, n);

  const Stillness stillness(trace, options);
  const std::vector<Run> runs = still_runs(stillness);
  const double period = trace_dt > 0.0 ? trace_dt : controller::kControlPeriod_s;
  const StretchContext context{stillness, runs, period, trace_dt,
                               "estimating the noise needs at least " +
                                   std::to_string(options.min_samples) + " samples (" +
                                   short_text(static_cast<double>(options.min_samples) * period) +
                                   " s at " + short_text(1.0 / period) + " Hz)"};

  SensorNoiseReport report;
  report.trace = path;
  const Run used = !options.from_s && !options.to_s ? longest_still_stretch(context, report.stretch)
                                                    : given_stretch(context, report.stretch);

  report.from_s = t[used.begin];
  report.to_s = t[used.end - 1];
  report.samples = used.end - used.begin;
  const std::vector<double> ts(t.begin() + static_cast<std::ptrdiff_t>(used.begin),
                               t.begin() + static_cast<std::ptrdiff_t>(used.end));
  report.sample_period_s = median_step(ts, 0, ts.size());
  add_trace_warnings(trace, ts, report);

  const double residual_lag1_limit = std::max(0.1, 4.0 / std::sqrt(static_cast<double>(ts.size())));
  for (std::size_t i = 0; i < 6; ++i) {
    const std::vector<double> y(trace.wrench[i].begin() + static_cast<std::ptrdiff_t>(used.begin),
                                trace.wrench[i].begin() + static_cast<std::ptrdiff_t>(used.end));
    fit_component(i, ts, y, residual_lag1_limit, report);
  }
  report.config = {
      rms_config_value(report, 0, false, "controller.sensor.force_noise_std_N"),
      rms_config_value(report, 3, false, "controller.sensor.torque_noise_std_Nm"),
      rms_config_value(report, 0, true, "controller.sensor.force_drift_N_per_sqrt_s"),
      rms_config_value(report, 3, true, "controller.sensor.torque_drift_Nm_per_sqrt_s")};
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
