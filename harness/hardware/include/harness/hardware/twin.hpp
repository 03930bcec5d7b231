#pragma once
/// The simulated twin of a recorded run and how the two differ: the twin runs the run's config,
/// scene and seed in the Bullet simulation, with the command latency the run's echoed counters
/// show; then both traces are cut into their task phases, matched phase by phase (the k-th
/// occurrence of a phase of a layer with the k-th) and compared on phase-normalized time. Each
/// row (a phase's duration, wrench and TCP path; the estimates; the placement metrics) has a
/// verdict against the config's twin.tolerances.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/trial/trial.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_reader.hpp"

namespace wabench::harness {

struct TwinRow {
  std::string name;         ///< e.g. "transport_x@0 force mean (fz)", "mass estimate"
  std::string unit;         ///< of run, twin and difference
  double run = 0.0;         ///< the recorded run's value (NaN: not there)
  double twin = 0.0;        ///< the twin's
  double difference = 0.0;  ///< the compared difference (run - twin, or the rms difference)
  double tolerance = 0.0;
  bool pass = false;
};

struct TwinReport {
  int command_latency_cycles = 0;  ///< the twin's, from the run's command round trip
  std::vector<TwinRow> rows;
  nlohmann::json phases = nlohmann::json::array();  ///< per phase: every component's figures
  TrialResult run_metrics;
  TrialResult twin_metrics;
  trace::TraceGaps gaps;  ///< the run's timestamp gaps (missed packages)
  bool passed() const;
};

/// Median command round trip of a robot trace less one, in cycles (the twin's
/// trial.command_latency_cycles); -1 if the trace has no echoed counters.
int command_latency_from_trace(const trace::CsvTable& trace);

/// Compares a recorded run's trace and metrics with its twin's.
TwinReport compare_with_twin(const trace::CsvTable& run_trace, const TrialResult& run_metrics,
                             const trace::CsvTable& twin_trace, const TrialResult& twin_metrics,
                             const TwinTolerances& tolerances);

nlohmann::json to_json(const TwinReport& report);
/// The printed table: one line per row, its verdict last.
std::string format_twin_table(const TwinReport& report);

}  // namespace wabench::harness
