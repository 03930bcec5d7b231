#pragma once
// What the sweep and bench commands share: trial configs as sweeps of one cell, and the trial
// function that fills a sweep's metric columns.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/sweep/sweep_runner.hpp"
#include "harness/sweep/sweep_spec.hpp"
#include "harness/trial/trial.hpp"

namespace wabench::apps {

/// A planned trial's config, its seed the plan's.
harness::TrialConfig planned_config(const harness::TrialPlan& plan);

/// The metric columns of a sweep (per-layer ones sized by its largest stack) and the trial
/// function that fills them.
struct TrialRunner {
  std::vector<std::string> columns;
  harness::TrialFunction trial;
};
TrialRunner trial_runner(const harness::SweepSpec& spec);

/// A sweep config (axes, base or base_file), not a trial config.
bool is_sweep(const nlohmann::json& j);

}  // namespace wabench::apps
