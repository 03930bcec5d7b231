#include "trial_sweep.hpp"

#include <algorithm>
#include <utility>

namespace wabench::apps {
namespace {

namespace hs = harness;
using nlohmann::json;

hs::TrialOutcome run_one(const hs::TrialPlan& plan, const std::string& trace_path,
                         int layer_columns) {
  const hs::TrialResult r = hs::run_trial(planned_config(plan), trace_path);
  hs::TrialOutcome o;
  o.status = r.status;
  o.metrics = hs::metric_values(r.metrics);
  const auto layers = hs::layer_metric_values(r.layers, layer_columns);
  o.metrics.insert(o.metrics.end(), layers.begin(), layers.end());
  o.sim_time_s = r.sim_time_s;
  o.physics_steps = r.physics_steps;
  return o;
}

// The largest placement.layers over the sweep's cells: the per-layer columns it needs.
int max_layers(const hs::SweepSpec& spec) {
  int layers = 1;
  for (long cell = 0; cell < spec.cell_count(); ++cell) {
    const json config = hs::plan_trial(spec, cell * spec.trials_per_cell).config;
    layers = std::max(layers, config.at("controller").at("placement").at("layers").get<int>());
  }
  return layers;
}

}  // namespace

hs::TrialConfig planned_config(const hs::TrialPlan& plan) {
  hs::TrialConfig config = hs::trial_config_from_json(plan.config);
  config.trial.seed = plan.seed;
  return config;
}

TrialRunner trial_runner(const hs::SweepSpec& spec) {
  const int layer_columns = max_layers(spec);
  TrialRunner r;
  r.columns = hs::metric_names();
  for (auto& name : hs::layer_metric_names(layer_columns)) r.columns.push_back(std::move(name));
  r.trial = [layer_columns](const hs::TrialPlan& plan, const std::string& trace) {
    return run_one(plan, trace, layer_columns);
  };
  return r;
}

bool is_sweep(const json& j) {
  return j.contains("axes") || j.contains("base") || j.contains("base_file");
}

}  // namespace wabench::apps
