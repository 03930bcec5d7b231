#include "harness/hardware/twin.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "controller/number_text.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kAxes[] = {"x", "y", "z"};

// One phase of one layer, its k-th occurrence: `rows` rows of a trace from `begin`.
struct Segment {
  std::string key;  // "phase@layer#k"
  std::string phase;
  int layer = 0;
  trace::TraceReader::Position begin;
  std::size_t rows = 0;
  double first_time_s = 0.0, last_time_s = 0.0;
};

// What a trace's phases are and the estimates at layer 0's release (else in the last row), from
// one pass over it.
struct Outline {
  std::vector<Segment> segments;
  double mass_kg = kNaN;
  double com_used_m[2] = {kNaN, kNaN};
};

Outline outline_of(const std::string& path) {
  trace::TraceReader t(path);
  const std::size_t phase = t.column_index("phase"), layer = t.column_index("layer");
  const std::size_t time = t.column_index("time_s"), mass = t.column_index("mass_kg");
  const std::size_t com[2] = {t.column_index("com_used_x_m"), t.column_index("com_used_y_m")};
  Outline out;
  std::map<std::string, int> seen;
  bool released = false;
  while (t.next()) {
    const std::string& p = t.fields()[phase];
    const int l = static_cast<int>(t.number(layer));
    if (out.segments.empty() || out.segments.back().phase != p || out.segments.back().layer != l) {
      const std::string base = p + "@" + std::to_string(l);
      const int k = seen[base]++;
      out.segments.push_back({base + (k > 0 ? "#" + std::to_string(k + 1) : ""), p, l, t.position(),
                              0, t.number(time), 0.0});
    }
    Segment& s = out.segments.back();
    ++s.rows;
    s.last_time_s = t.number(time);
    if (released) continue;
    released = p == "release" && l == 0;
    out.mass_kg = t.number(mass);
    for (int k = 0; k < 2; ++k) out.com_used_m[k] = t.number(com[k]);
  }
  return out;
}

// Row (within its segment) of a segment of n rows at phase-normalized time u in [0, 1).
std::size_t at(std::size_t n, double u) {
  return std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
}

// The compared columns: the conditioned force and torque, then the TCP position.
constexpr int kWrenchColumns = 6;
constexpr int kColumns = 9;
std::string compared_column(int j) {
  if (j < 3) return std::string("f_") + kAxes[j] + "_N";
  if (j < 6) return std::string("tau_tcp_") + kAxes[j - 3] + "_Nm";
  return std::string("tcp_") + kAxes[j - 6] + "_m";
}

// A reader walking one segment forward, summing each wrench column over every row it passes.
class SegmentCursor {
 public:
  SegmentCursor(trace::TraceReader& reader, const Segment& s) : r_(reader), n_(s.rows) {
    for (int j = 0; j < kColumns; ++j) cols_[j] = r_.column_index(compared_column(j));
    r_.seek(s.begin);
    r_.next();
    add();
  }
  // To row `target` of the segment (never back).
  void advance_to(std::size_t target) {
    while (rel_ < target) {
      r_.next();
      ++rel_;
      add();
    }
  }
  double value(int j) const { return r_.number(cols_[j]); }
  // The mean of wrench column j over the whole segment.
  double mean(int j) {
    advance_to(n_ - 1);
    return sum_[j] / static_cast<double>(n_);
  }

 private:
  void add() {
    for (int j = 0; j < kWrenchColumns; ++j) sum_[j] += value(j);
  }
  trace::TraceReader& r_;
  std::size_t n_;
  std::size_t rel_ = 0;
  std::size_t cols_[kColumns] = {};
  double sum_[kWrenchColumns] = {};
};

// Phase-normalized comparison of two segments: per wrench column the means and the rms
// difference, and the TCP path's rms distance.
struct Compared {
  double mean_run[kWrenchColumns] = {}, mean_twin[kWrenchColumns] = {};
  double rms_difference[kWrenchColumns] = {};
  double tcp_rms_m = 0.0;
};

Compared compare(trace::TraceReader& a, const Segment& sa, trace::TraceReader& b,
                 const Segment& sb) {
  SegmentCursor ca(a, sa), cb(b, sb);
  const std::size_t m = std::min(sa.rows, sb.rows);
  double sq[kWrenchColumns] = {}, tcp_sq = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(m);
    ca.advance_to(at(sa.rows, u));
    cb.advance_to(at(sb.rows, u));
    for (int j = 0; j < kWrenchColumns; ++j) {
      const double d = ca.value(j) - cb.value(j);
      sq[j] += d * d;
    }
    for (int j = kWrenchColumns; j < kColumns; ++j) {
      const double d = ca.value(j) - cb.value(j);
      tcp_sq += d * d;
    }
  }
  Compared c;
  for (int j = 0; j < kWrenchColumns; ++j) {
    c.mean_run[j] = ca.mean(j);
    c.mean_twin[j] = cb.mean(j);
    c.rms_difference[j] = std::sqrt(sq[j] / static_cast<double>(m));
  }
  c.tcp_rms_m = std::sqrt(tcp_sq / static_cast<double>(m));
  return c;
}

double duration(const Segment& s) {
  // Rows at the control period: last minus first plus one period.
  if (s.rows < 2) return s.rows > 0 ? 0.0 : kNaN;
  return (s.last_time_s - s.first_time_s) * static_cast<double>(s.rows) /
         static_cast<double>(s.rows - 1);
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

void CommandLatency::add(std::size_t row, const std::string& phase,
                         const std::string& echoed_counter) {
  if (echoed_counter.empty() || phase == "done") return;
  const long e = std::stol(echoed_counter);
  // The counter sent after the package of row i is i + 1 (one command per package).
  if (e > 0) ++trips_[static_cast<long>(row) + 1 - e];
}

int CommandLatency::cycles() const {
  long n = 0;
  for (const auto& [trip, count] : trips_) n += count;
  if (n == 0) return -1;
  // The median of the round trips: the middle one, or the mean of the middle two.
  const auto nth = [this](long i) {
    for (const auto& [trip, count] : trips_) {
      if (i < count) return static_cast<double>(trip);
      i -= count;
    }
    return kNaN;
  };
  const double median = 0.5 * (nth((n - 1) / 2) + nth(n / 2));
  return std::max(0, static_cast<int>(std::lround(median)) - 1);
}

int command_latency_from_trace(const std::string& trace_path) {
  trace::TraceReader t(trace_path);
  const auto echo = t.find_column("echoed_counter");
  if (!echo) return -1;
  const std::size_t phase = t.column_index("phase");
  CommandLatency latency;
  while (t.next()) latency.add(t.row(), t.fields()[phase], t.fields()[*echo]);
  return latency.cycles();
}

namespace {

// The conditioned force and torque of one phase, run against twin: per group the component whose
// mean differs most and the largest rms difference; then the TCP path.
void compare_wrench_and_path(trace::TraceReader& run, const Segment& sr, trace::TraceReader& twin,
                             const Segment& st, const TwinTolerances& tol, nlohmann::json& phase,
                             TwinReport& report) {
  const bool contact = sr.phase == "grasp" || sr.phase == "release";
  struct Group {
    const char* label;
    const char* unit;
    int first;  // its first column in Compared
    double mean_tol, rms_tol;
  };
  const Group force{"force", "N", 0, contact ? tol.contact_force_mean_N : tol.force_mean_N,
                    contact ? tol.contact_force_rms_N : tol.force_rms_N};
  const Group torque{"torque", "Nm", 3, tol.torque_mean_Nm, tol.torque_rms_Nm};
  const Compared c = compare(run, sr, twin, st);
  for (const Group& g : {force, torque}) {
    // The component that differs most, per statistic.
    TwinRow worst_mean = row("", g.unit, 0, 0, 0, g.mean_tol);
    TwinRow worst_rms = row("", g.unit, 0, 0, 0, g.rms_tol);
    double best_mean = -1.0, best_rms = -1.0;
    for (int j = g.first; j < g.first + 3; ++j) {
      const std::string col = compared_column(j);
      phase[col] = {{"mean_run", c.mean_run[j]},
                    {"mean_twin", c.mean_twin[j]},
                    {"rms_difference", c.rms_difference[j]}};
      const double dm = c.mean_run[j] - c.mean_twin[j];
      if (std::abs(dm) > best_mean) {
        best_mean = std::abs(dm);
        worst_mean = row(sr.key + " " + g.label + " mean (" + col + ")", g.unit, c.mean_run[j],
                         c.mean_twin[j], dm, g.mean_tol);
      }
      if (c.rms_difference[j] > best_rms) {
        best_rms = c.rms_difference[j];
        worst_rms = row(sr.key + " " + g.label + " rms difference (" + col + ")", g.unit, kNaN,
                        kNaN, c.rms_difference[j], g.rms_tol);
      }
    }
    report.rows.push_back(worst_mean);
    report.rows.push_back(worst_rms);
  }
  phase["tcp_rms_distance_m"] = c.tcp_rms_m;
  report.rows.push_back(
      row(sr.key + " TCP path rms distance", "m", kNaN, kNaN, c.tcp_rms_m, tol.tcp_rms_m));
}

// Phase by phase: the k-th occurrence of a phase of a layer in the run against the twin's;
// a phase in one and not the other fails. Each pair is read again from its first row.
void compare_phases(const std::string& run_path, const Outline& run, const std::string& twin_path,
                    const Outline& twin, const TwinTolerances& tol, TwinReport& report) {
  std::map<std::string, const Segment*> twin_by_key;
  for (const auto& s : twin.segments) twin_by_key[s.key] = &s;
  trace::TraceReader run_reader(run_path), twin_reader(twin_path);

  for (const Segment& sr : run.segments) {
    const auto it = twin_by_key.find(sr.key);
    nlohmann::json phase = {{"phase", sr.key}};
    const double dur_run = duration(sr);
    if (it == twin_by_key.end()) {
      report.rows.push_back(
          row(sr.key + " duration (not in the twin)", "s", dur_run, kNaN, kNaN, tol.duration_s));
      report.rows.back().pass = false;
      continue;
    }
    const Segment& st = *it->second;
    const double dur_twin = duration(st);
    report.rows.push_back(row(sr.key + " duration", "s", dur_run, dur_twin, dur_run - dur_twin,
                              std::max(tol.duration_s, tol.duration_share * dur_run)));
    phase["duration_s"] = {{"run", dur_run}, {"twin", dur_twin}};
    // Before the first tare the conditioned wrench still holds the sensor's own bias.
    const bool tared = sr.phase != "startup_tare";
    if (tared && sr.rows >= 2 && st.rows >= 2)
      compare_wrench_and_path(run_reader, sr, twin_reader, st, tol, phase, report);
    report.phases.push_back(phase);
  }
  for (const Segment& st : twin.segments) {
    const bool in_run = std::any_of(run.segments.begin(), run.segments.end(),
                                    [&](const Segment& s) { return s.key == st.key; });
    if (!in_run) {
      report.rows.push_back(row(st.key + " duration (not in the run)", "s", kNaN, duration(st),
                                kNaN, tol.duration_s));
      report.rows.back().pass = false;
    }
  }
}

// The estimates handed to eq. 17, the placement metrics, the status and the observed verdict.
void compare_outcomes(const Outline& run, const TrialResult& run_metrics, const Outline& twin,
                      const TrialResult& twin_metrics, const TwinTolerances& tol,
                      TwinReport& report) {
  const double mr = run.mass_kg, mt = twin.mass_kg;
  report.rows.push_back(row("mass estimate", "kg", mr, mt, mr - mt, tol.mass_kg));
  for (int k = 0; k < 2; ++k) {
    const double a = run.com_used_m[k], b = twin.com_used_m[k];
    report.rows.push_back(
        row(std::string("CoM estimate r_") + kAxes[k], "m", a, b, a - b, tol.com_m));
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

TwinReport compare_with_twin(const std::string& run_trace, const TrialResult& run_metrics,
                             const std::string& twin_trace, const TrialResult& twin_metrics,
                             const TwinTolerances& tol) {
  TwinReport report;
  report.run_metrics = run_metrics;
  report.twin_metrics = twin_metrics;
  const Outline run = outline_of(run_trace);
  const Outline twin = outline_of(twin_trace);
  compare_phases(run_trace, run, twin_trace, twin, tol, report);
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
