#include "harness/sweep/compare.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness {
namespace {

using config::ConfigError;
using nlohmann::json;

struct Cell {
  json axes = json::object();
  std::map<std::string, std::vector<double>> values;  // metric -> per-trial values
};

struct Run {
  std::vector<std::string> grid_axes;
  std::vector<std::string> metrics;
  std::vector<Cell> cells;
};

// Grid axes of a run: a sweep's axes with "values" (sampled axes vary within a cell).
std::vector<std::string> grid_axes_of(const json& config, const std::string& where) {
  std::vector<std::string> names;
  if (!config.contains("axes")) return names;
  for (const auto& a : config.at("axes")) {
    if (!a.contains("values")) continue;
    if (a.contains("path")) {
      names.push_back(a.at("path").get<std::string>());
    } else if (a.contains("paths") && a.at("paths").is_array() && !a.at("paths").empty()) {
      names.push_back(a.at("paths").at(0).get<std::string>());
    } else {
      throw ConfigError(where + ": an axis without path or paths");
    }
  }
  return names;
}

Run load_run(const std::string& dir) {
  namespace fs = std::filesystem;
  for (const char* f : {"config.json", "trials.csv"}) {
    if (!fs::exists(fs::path(dir) / f))
      throw ConfigError(dir + ": not a run folder (no " + std::string(f) + ")");
  }
  // A run still going, killed or sharded holds fewer trials than its sweep: comparing it would
  // compare counts as much as results.
  if (fs::exists(fs::path(dir) / "manifest.json")) {
    const nlohmann::json m = config::read_json_file(dir + "/manifest.json");
    if (!m.value("completed", true))
      throw ConfigError(dir +
                        " is not complete (manifest.json: completed false); finish it with "
                        "wabench sweep --resume before comparing");
    if (m.value("shard", std::string("1/1")) != "1/1")
      throw ConfigError(dir + " is shard " + m.value("shard", std::string("?")) +
                        " of a sweep; wabench merge its shards and compare the merged folder");
  }
  Run run;
  run.grid_axes = grid_axes_of(config::read_json_file(dir + "/config.json"), dir + "/config.json");
  const trace::CsvTable table = trace::read_csv(dir + "/trials.csv");
  const std::string where = dir + "/trials.csv";
  std::size_t status_col = 0, cell_col = 0;
  try {
    status_col = table.column("status");
    cell_col = table.column("cell");
  } catch (const std::exception& e) {
    throw ConfigError(where + ": " + e.what());
  }
  std::vector<std::size_t> axis_cols;
  for (const auto& a : run.grid_axes) {
    const auto col = table.find_column(a);
    if (!col) throw ConfigError(where + ": no column for axis " + a);
    axis_cols.push_back(*col);
  }
  for (std::size_t c = status_col + 1; c < table.header.size(); ++c)
    run.metrics.push_back(table.header[c]);

  std::map<long, std::size_t> cell_slot;
  for (const auto& row : table.rows) {
    const long id = std::stol(row[cell_col]);
    auto [it, fresh] = cell_slot.emplace(id, run.cells.size());
    if (fresh) {
      Cell cell;
      for (std::size_t i = 0; i < axis_cols.size(); ++i)
        cell.axes[run.grid_axes[i]] = json::parse(row[axis_cols[i]]);
      run.cells.push_back(std::move(cell));
    }
    Cell& cell = run.cells[it->second];
    for (std::size_t c = status_col + 1; c < row.size(); ++c)
      cell.values[table.header[c]].push_back(row[c].empty() ? std::nan("") : std::stod(row[c]));
  }
  return run;
}

std::string join(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + "]";
}

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

}  // namespace

Comparison compare_runs(const std::string& dir_a, const std::string& dir_b,
                        const std::vector<std::string>& metrics) {
  const Run a = load_run(dir_a);
  const Run b = load_run(dir_b);
  const std::set<std::string> axes_a(a.grid_axes.begin(), a.grid_axes.end());
  const std::set<std::string> axes_b(b.grid_axes.begin(), b.grid_axes.end());
  if (axes_a != axes_b) {
    throw ConfigError("mismatched sweeps: " + dir_a + " has grid axes " + join(a.grid_axes) + ", " +
                      dir_b + " has " + join(b.grid_axes));
  }
  std::vector<std::string> names = metrics;
  if (names.empty()) {
    for (const auto& m : a.metrics)
      if (std::find(b.metrics.begin(), b.metrics.end(), m) != b.metrics.end()) names.push_back(m);
  }
  for (const auto& m : names) {
    for (const Run* r : {&a, &b}) {
      if (std::find(r->metrics.begin(), r->metrics.end(), m) == r->metrics.end()) {
        throw ConfigError("--metric " + m + ": not a column of " + (r == &a ? dir_a : dir_b) +
                          "/trials.csv (metrics: " + join(r->metrics) + ")");
      }
    }
  }

  Comparison out;
  out.dir_a = dir_a;
  out.dir_b = dir_b;
  out.grid_axes = a.grid_axes;
  std::vector<bool> b_matched(b.cells.size(), false);
  for (const Cell& ca : a.cells) {
    std::size_t j = 0;
    while (j < b.cells.size() && !(b.cells[j].axes == ca.axes)) ++j;
    if (j == b.cells.size()) {
      out.only_in_a.push_back(ca.axes);
      continue;
    }
    b_matched[j] = true;
    const Cell& cb = b.cells[j];
    CellComparison cc;
    cc.axes = ca.axes;
    for (const auto& m : names) {
      MetricComparison mc;
      mc.metric = m;
      mc.a = summarize(ca.values.at(m));
      mc.b = summarize(cb.values.at(m));
      mc.welch = welch_test(ca.values.at(m), cb.values.at(m));
      cc.metrics.push_back(mc);
    }
    out.cells.push_back(std::move(cc));
  }
  for (std::size_t j = 0; j < b.cells.size(); ++j)
    if (!b_matched[j]) out.only_in_b.push_back(b.cells[j].axes);
  if (out.cells.empty())
    throw ConfigError("no cell of " + dir_a + " matches a cell of " + dir_b + " by its axes");
  return out;
}

FailRule parse_fail_rule(const std::string& text) {
  const auto colon = text.rfind(':');
  FailRule rule;
  std::size_t used = 0;
  bool ok = colon != std::string::npos && colon > 0 && colon + 1 < text.size();
  if (ok) {
    rule.metric = text.substr(0, colon);
    try {
      rule.delta = std::stod(text.substr(colon + 1), &used);
    } catch (const std::exception&) {
      ok = false;
    }
    ok = ok && used == text.size() - colon - 1 && std::isfinite(rule.delta);
  }
  if (!ok) {
    throw ConfigError("--fail-if " + text +
                      ": expected METRIC:DELTA (e.g. correction_command_error_m:0.0005, "
                      "balanced:-0.1)");
  }
  return rule;
}

std::vector<Regression> find_regressions(const Comparison& comparison,
                                         const std::vector<FailRule>& rules, double alpha) {
  std::vector<Regression> found;
  for (const auto& rule : rules) {
    bool known = false;
    for (const auto& cell : comparison.cells) {
      for (const auto& m : cell.metrics) {
        if (m.metric != rule.metric) continue;
        known = true;
        const double d = m.b.mean - m.a.mean;
        if (!std::isfinite(d)) continue;
        const bool beyond = rule.delta >= 0.0 ? d > rule.delta : d < rule.delta;
        const bool significant = !m.welch.valid || m.welch.p_value < alpha;
        if (beyond && significant)
          found.push_back({rule, cell.axes, d, m.welch.valid ? m.welch.p_value : std::nan("")});
      }
    }
    if (!known) throw ConfigError("--fail-if " + rule.metric + ": not a compared metric");
  }
  return found;
}

json to_json(const Comparison& c, const std::vector<Regression>& regressions) {
  json out = {{"a", c.dir_a},
              {"b", c.dir_b},
              {"grid_axes", c.grid_axes},
              {"cells", json::array()},
              {"only_in_a", c.only_in_a},
              {"only_in_b", c.only_in_b}};
  for (const auto& cell : c.cells) {
    json metrics = json::object();
    for (const auto& m : cell.metrics) {
      metrics[m.metric] = {{"a_count", m.a.count},
                           {"a_mean", num(m.a.mean)},
                           {"a_std", num(m.a.std)},
                           {"b_count", m.b.count},
                           {"b_mean", num(m.b.mean)},
                           {"b_std", num(m.b.std)},
                           {"difference", num(m.b.mean - m.a.mean)},
                           {"ci95_low", m.welch.valid ? num(m.welch.ci95_low) : json(nullptr)},
                           {"ci95_high", m.welch.valid ? num(m.welch.ci95_high) : json(nullptr)},
                           {"p_value", m.welch.valid ? num(m.welch.p_value) : json(nullptr)}};
    }
    out["cells"].push_back({{"axes", cell.axes}, {"metrics", metrics}});
  }
  json regs = json::array();
  for (const auto& r : regressions) {
    regs.push_back({{"metric", r.rule.metric},
                    {"delta", r.rule.delta},
                    {"axes", r.axes},
                    {"difference", r.difference},
                    {"p_value", num(r.p_value)}});
  }
  out["regressions"] = regs;
  out["regressed"] = !regressions.empty();
  return out;
}

}  // namespace wabench::harness
