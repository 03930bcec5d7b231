#pragma once
/// The simulated twin of a recorded run and how the two differ: the twin runs the run's config,
/// scene and seed in the Bullet simulation, with the command latency the run's echoed counters
/// show; then both traces are cut into their task phases, matched phase by phase (the k-th
/// occurrence of a phase of a layer with the k-th) and compared on phase-normalized time. Each
/// row (a phase's duration, wrench and TCP path; the estimates; the placement metrics) has a
/// verdict against the config's twin.tolerances.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/trial/trial.hpp"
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

/// The command round trips of a robot trace, row by row: the runner's sequence counter as the
/// robot program echoes it. Memory: one count per distinct round trip.
class CommandLatency {
 public:
  /// Row `row` (from 0) of phase `phase` with the echoed counter's text (empty: none).
  void add(std::size_t row, const std::string& phase, const std::string& echoed_counter);
  /// The median round trip less one, in cycles (the twin's trial.command_latency_cycles); -1
  /// without echoed counters.
  int cycles() const;

 private:
  std::map<long, long> trips_;  // round trip [cycles] -> rows
};

/// CommandLatency over the trace at the path; -1 if it has no echoed counters.
int command_latency_from_trace(const std::string& trace_path);

/// Compares a recorded run's trace and metrics with its twin's, both traces read from their
/// files one row at a time (each phase pair read again from its first row).
TwinReport compare_with_twin(const std::string& run_trace, const TrialResult& run_metrics,
                             const std::string& twin_trace, const TrialResult& twin_metrics,
                             const TwinTolerances& tolerances);

nlohmann::json to_json(const TwinReport& report);
/// The printed table: one line per row, its verdict last.
std::string format_twin_table(const TwinReport& report);

}  // namespace wabench::harness
