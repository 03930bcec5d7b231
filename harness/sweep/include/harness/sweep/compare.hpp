#pragma once
/// Comparing two run folders (wabench run or sweep): cells matched by their grid-axis values,
/// per metric both means, the difference B - A with its 95 % interval and Welch's test, and
/// regression rules for CI gates.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/results/stats.hpp"

namespace wabench::harness {

struct MetricComparison {
  std::string metric;
  Summary a, b;
  WelchResult welch;  ///< of b - a; invalid when either side has fewer than two values
};

struct CellComparison {
  nlohmann::json axes;  ///< grid-axis values of the cell (config path -> value)
  std::vector<MetricComparison> metrics;
};

struct Comparison {
  std::string dir_a, dir_b;
  std::vector<std::string> grid_axes;                ///< config paths, shared by both runs
  std::vector<CellComparison> cells;                 ///< in A's cell order
  std::vector<nlohmann::json> only_in_a, only_in_b;  ///< axes of unmatched cells
};

/// Compares the folders' trials.csv, every metric both have (or only `metrics` when given).
/// Throws ConfigError when a folder lacks its files, when the runs have different grid axes,
/// when no cell matches, or when a named metric is missing.
Comparison compare_runs(const std::string& dir_a, const std::string& dir_b,
                        const std::vector<std::string>& metrics = {});

/// "METRIC:DELTA": B regresses when mean(B) - mean(A) > DELTA for DELTA >= 0 (larger is worse,
/// e.g. an error) or < DELTA for DELTA < 0 (smaller is worse, e.g. balanced), in a cell where
/// the difference is also significant (Welch p < alpha; without the test, the difference
/// alone decides).
struct FailRule {
  std::string metric;
  double delta = 0.0;
};
FailRule parse_fail_rule(const std::string& text);

struct Regression {
  FailRule rule;
  nlohmann::json axes;
  double difference = 0.0;
  double p_value = 1.0;
};
std::vector<Regression> find_regressions(const Comparison& comparison,
                                         const std::vector<FailRule>& rules, double alpha);

nlohmann::json to_json(const Comparison& comparison, const std::vector<Regression>& regressions);

}  // namespace wabench::harness
