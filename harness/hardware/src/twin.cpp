#include "harness/hardware/twin.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "controller/number_text.hpp"
#include "harness/results/stats.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kAxes[] = {"x", "y", "z"};

// One phase of one layer, its k-th occurrence: rows [begin, end) of a trace.
struct Segment {
  std::string key;  // "phase@layer#k"
  std::string phase;
  int layer = 0;
  std::size_t begin = 0, end = 0;
};

std::vector<Segment> segments(const trace::CsvTable& t) {
  const std::size_t phase = t.column("phase");
  const std::size_t layer = t.column("layer");
  std::vector<Segment> out;
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string& p = t.rows[i][phase];
    const int l = std::stoi(t.rows[i][layer]);
    if (out.empty() || out.back().phase != p || out.back().layer != l) {
      const std::string base = p + "@" + std::to_string(l);
      const int k = seen[base]++;
      out.push_back({base + (k > 0 ? "#" + std::to_string(k + 1) : ""), p, l, i, i});
    }
    out.back().end = i + 1;
  }
  return out;
}

// Row of a segment of n rows at phase-normalized time u in [0, 1).
std::size_t at(const Segment& s, double u) {
  const std::size_t n = s.end - s.begin;
  return s.begin + std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
}

double value(const trace::CsvTable& t, std::size_t row, std::size_t col) {
  return trace::parse_trace_number(t.rows[row][col], "trace");
}

// Phase-normalized comparison of columns over two segments: means and rms difference.
struct Compared {
  double mean_run = 0.0, mean_twin = 0.0, rms_difference = 0.0;
};

Compared compare(const trace::CsvTable& a, const Segment& sa, std::size_t ca,
                 const trace::CsvTable& b, const Segment& sb, std::size_t cb) {
  Compared c;
  const std::size_t na = sa.end - sa.begin, nb = sb.end - sb.begin;
  for (std::size_t i = sa.begin; i < sa.end; ++i) c.mean_run += value(a, i, ca);
  for (std::size_t i = sb.begin; i < sb.end; ++i) c.mean_twin += value(b, i, cb);
  c.mean_run /= static_cast<double>(na);
  c.mean_twin /= static_cast<double>(nb);
  const std::size_t m = std::min(na, nb);
  double sq = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(m);
    const double d = value(a, at(sa, u), ca) - value(b, at(sb, u), cb);
    sq += d * d;
  }
  c.rms_difference = std::sqrt(sq / static_cast<double>(m));
  return c;
}

double tcp_rms(const trace::CsvTable& a, const Segment& sa, const trace::CsvTable& b,
               const Segment& sb) {
  const std::size_t na = sa.end - sa.begin, nb = sb.end - sb.begin;
  const std::size_t m = std::min(na, nb);
  std::size_t ca[3], cb[3];
  for (int k = 0; k < 3; ++k) {
    ca[k] = a.column(std::string("tcp_") + kAxes[k] + "_m");
    cb[k] = b.column(std::string("tcp_") + kAxes[k] + "_m");
  }
  double sq = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(m);
    const std::size_t ia = at(sa, u);
    const std::size_t ib = at(sb, u);
    for (int j = 0; j < 3; ++j) {
      const double d = value(a, ia, ca[j]) - value(b, ib, cb[j]);
      sq += d * d;
    }
  }
  return std::sqrt(sq / static_cast<double>(m));
}

double duration(const trace::CsvTable& t, const Segment& s, std::size_t time_col) {
  // Rows at the control period: last minus first plus one period.
  if (s.end - s.begin < 2) return s.end > s.begin ? 0.0 : kNaN;
  const double first = value(t, s.begin, time_col), last = value(t, s.end - 1, time_col);
  return (last - first) * static_cast<double>(s.end - s.begin) /
         static_cast<double>(s.end - s.begin - 1);
}

// The value of a column at layer 0's release, else in the last row.
double at_release(const trace::CsvTable& t, const std::string& column) {
  const std::size_t c = t.column(column), phase = t.column("phase"), layer = t.column("layer");
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i][phase] == "release" && t.rows[i][layer] == "0") return value(t, i, c);
  return t.rows.empty() ? kNaN : value(t, t.rows.size() - 1, c);
}

TwinRow row(std::string name, std::string unit, double run, double twin, double difference,
            double tolerance) {
  TwinRow r{std::move(name), std::move(unit), run, twin, difference, tolerance, false};
  r.pass = std::isfinite(difference) ? std::abs(difference) <= tolerance
                                     : !std::isfinite(run) && !std::isfinite(twin);
  return r;
}

}  // namespace

bool TwinReport::passed() const {
  return std::all_of(rows.begin(), rows.end(), [](const TwinRow& r) { return r.pass; });
}

int command_latency_from_trace(const trace::CsvTable& t) {
  const auto echo = t.find_column("echoed_counter");
  if (!echo) return -1;
  const std::size_t phase = t.column("phase");
  std::vector<double> trips;
  for (std::size_t j = 0; j < t.rows.size(); ++j) {
    const std::string& text = t.rows[j][*echo];
    if (text.empty() || t.rows[j][phase] == "done") continue;
    const long e = std::stol(text);
    // The counter sent after the package of row i is i + 1 (one command per package).
    if (e > 0) trips.push_back(static_cast<double>(static_cast<long>(j) + 1 - e));
  }
  if (trips.empty()) return -1;
  return std::max(0, static_cast<int>(std::lround(summarize(trips).median)) - 1);
}

namespace {

// The conditioned force and torque of one phase, run against twin: per group the component whose
// mean differs most and the largest rms difference; then the TCP path.
void compare_wrench_and_path(const trace::CsvTable& run, const Segment& sr,
                             const trace::CsvTable& twin, const Segment& st,
                             const TwinTolerances& tol, nlohmann::json& phase, TwinReport& report) {
  const bool contact = sr.phase == "grasp" || sr.phase == "release";
  struct Group {
    const char* label;
    const char* prefix;
    const char* unit;
    double mean_tol, rms_tol;
  };
  const Group force{"force", "f", "N", contact ? tol.contact_force_mean_N : tol.force_mean_N,
                    contact ? tol.contact_force_rms_N : tol.force_rms_N};
  const Group torque{"torque", "tau_tcp", "Nm", tol.torque_mean_Nm, tol.torque_rms_Nm};
  for (const Group& g : {force, torque}) {
    // The component that differs most, per statistic.
    TwinRow worst_mean = row("", g.unit, 0, 0, 0, g.mean_tol);
    TwinRow worst_rms = row("", g.unit, 0, 0, 0, g.rms_tol);
    double best_mean = -1.0, best_rms = -1.0;
    for (const char* axis : kAxes) {
      const std::string col = std::string(g.prefix) + "_" + axis + "_" + g.unit;
      const Compared c = compare(run, sr, run.column(col), twin, st, twin.column(col));
      phase[col] = {{"mean_run", c.mean_run},
                    {"mean_twin", c.mean_twin},
                    {"rms_difference", c.rms_difference}};
      const double dm = c.mean_run - c.mean_twin;
      if (std::abs(dm) > best_mean) {
        best_mean = std::abs(dm);
        worst_mean = row(sr.key + " " + g.label + " mean (" + col + ")", g.unit, c.mean_run,
                         c.mean_twin, dm, g.mean_tol);
      }
      if (c.rms_difference > best_rms) {
        best_rms = c.rms_difference;
        worst_rms = row(sr.key + " " + g.label + " rms difference (" + col + ")", g.unit, kNaN,
                        kNaN, c.rms_difference, g.rms_tol);
      }
    }
    report.rows.push_back(worst_mean);
    report.rows.push_back(worst_rms);
  }
  const double d = tcp_rms(run, sr, twin, st);
  phase["tcp_rms_distance_m"] = d;
  report.rows.push_back(row(sr.key + " TCP path rms distance", "m", kNaN, kNaN, d, tol.tcp_rms_m));
}

// Phase by phase: the k-th occurrence of a phase of a layer in the run against the twin's;
// a phase in one and not the other fails.
void compare_phases(const trace::CsvTable& run, const trace::CsvTable& twin,
                    const TwinTolerances& tol, TwinReport& report) {
  const auto run_segments = segments(run);
  const auto twin_segments = segments(twin);
  std::map<std::string, const Segment*> twin_by_key;
  for (const auto& s : twin_segments) twin_by_key[s.key] = &s;
  const std::size_t time_run = run.column("time_s"), time_twin = twin.column("time_s");

  for (const Segment& sr : run_segments) {
    const auto it = twin_by_key.find(sr.key);
    nlohmann::json phase = {{"phase", sr.key}};
    const double dur_run = duration(run, sr, time_run);
    if (it == twin_by_key.end()) {
      report.rows.push_back(
          row(sr.key + " duration (not in the twin)", "s", dur_run, kNaN, kNaN, tol.duration_s));
      report.rows.back().pass = false;
      continue;
    }
    const Segment& st = *it->second;
    const double dur_twin = duration(twin, st, time_twin);
    report.rows.push_back(row(sr.key + " duration", "s", dur_run, dur_twin, dur_run - dur_twin,
                              std::max(tol.duration_s, tol.duration_share * dur_run)));
    phase["duration_s"] = {{"run", dur_run}, {"twin", dur_twin}};
    // Before the first tare the conditioned wrench still holds the sensor's own bias.
    const bool tared = sr.phase != "startup_tare";
    if (tared && sr.end - sr.begin >= 2 && st.end - st.begin >= 2)
      compare_wrench_and_path(run, sr, twin, st, tol, phase, report);
    report.phases.push_back(phase);
  }
  for (const Segment& st : twin_segments) {
    const bool in_run = std::any_of(run_segments.begin(), run_segments.end(),
                                    [&](const Segment& s) { return s.key == st.key; });
    if (!in_run) {
      report.rows.push_back(row(st.key + " duration (not in the run)", "s", kNaN,
                                duration(twin, st, time_twin), kNaN, tol.duration_s));
      report.rows.back().pass = false;
    }
  }
}

// The estimates handed to eq. 17, the placement metrics, the status and the observed verdict.
void compare_outcomes(const trace::CsvTable& run, const TrialResult& run_metrics,
                      const trace::CsvTable& twin, const TrialResult& twin_metrics,
                      const TwinTolerances& tol, TwinReport& report) {
  const double mr = at_release(run, "mass_kg"), mt = at_release(twin, "mass_kg");
  report.rows.push_back(row("mass estimate", "kg", mr, mt, mr - mt, tol.mass_kg));
  for (const char* axis : {"x", "y"}) {
    const std::string col = std::string("com_used_") + axis + "_m";
    const double a = at_release(run, col), b = at_release(twin, col);
    report.rows.push_back(row(std::string("CoM estimate r_") + axis, "m", a, b, a - b, tol.com_m));
  }
  const auto names = metric_names();
  const auto rv = metric_values(run_metrics.metrics);
  const auto tv = metric_values(twin_metrics.metrics);
  for (const char* m : {"correction_command_error_m", "release_error_m", "execution_error_m",
                        "release_com_to_line_m", "transport_sag_m"}) {
    const std::size_t i =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), m) - names.begin());
    report.rows.push_back(row(m, "m", rv[i], tv[i], rv[i] - tv[i], tol.placement_m));
  }
  TwinRow status = row("status (" + run_metrics.status + " / " + twin_metrics.status + ")", "",
                       kNaN, kNaN, kNaN, 0.0);
  status.pass = run_metrics.status == twin_metrics.status;
  report.rows.push_back(status);
  if (std::isfinite(run_metrics.metrics.balanced)) {
    TwinRow b = row("balanced (observed / physics)", "", run_metrics.metrics.balanced,
                    twin_metrics.metrics.balanced,
                    run_metrics.metrics.balanced - twin_metrics.metrics.balanced, 0.0);
    report.rows.push_back(b);
  }
}

}  // namespace

TwinReport compare_with_twin(const trace::CsvTable& run, const TrialResult& run_metrics,
                             const trace::CsvTable& twin, const TrialResult& twin_metrics,
                             const TwinTolerances& tol) {
  TwinReport report;
  report.run_metrics = run_metrics;
  report.twin_metrics = twin_metrics;
  compare_phases(run, twin, tol, report);
  compare_outcomes(run, run_metrics, twin, twin_metrics, tol, report);
  return report;
}

nlohmann::json to_json(const TwinReport& r) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows)
    rows.push_back({{"name", row.name},
                    {"unit", row.unit},
                    {"run", number(row.run)},
                    {"twin", number(row.twin)},
                    {"difference", number(row.difference)},
                    {"tolerance", row.tolerance},
                    {"pass", row.pass}});
  return {{"passed", r.passed()},
          {"command_latency_cycles", r.command_latency_cycles},
          {"run_status", r.run_metrics.status},
          {"twin_status", r.twin_metrics.status},
          {"rows", rows},
          {"phases", r.phases},
          {"run_gaps",
           {{"count", r.gaps.count},
            {"largest_s", r.gaps.largest_s},
            {"largest_line", r.gaps.largest_line}}}};
}

std::string format_twin_table(const TwinReport& r) {
  const auto num = controller::table_number_text;
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-62s %11s %11s %11s %10s %5s  %s\n", "row", "run", "twin",
                "difference", "tolerance", "unit", "verdict");
  out += line;
  for (const auto& row : r.rows) {
    std::snprintf(line, sizeof line, "%-62s %11s %11s %11s %10s %5s  %s\n", row.name.c_str(),
                  num(row.run).c_str(), num(row.twin).c_str(), num(row.difference).c_str(),
                  num(row.tolerance).c_str(), row.unit.c_str(), row.pass ? "pass" : "FAIL");
    out += line;
  }
  long failed =
      std::count_if(r.rows.begin(), r.rows.end(), [](const TwinRow& x) { return !x.pass; });
  std::snprintf(line, sizeof line, "%zu rows, %ld failed; twin command latency %d cycles\n",
                r.rows.size(), failed, r.command_latency_cycles);
  out += line;
  out += trace_gaps_text(r.gaps) + "\n";
  return out;
}

}  // namespace wabench::harness
