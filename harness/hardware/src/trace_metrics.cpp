#include "harness/hardware/trace_metrics.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "harness/sweep/sweep_runner.hpp"
#include "harness/world/world.hpp"
#include "robot/trace/run_files.hpp"

namespace wabench::harness {
namespace {

namespace ctl = controller;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix3d rotation(const ctl::Vec6& pose) {
  const Eigen::Vector3d rv = pose.tail<3>();
  const double angle = rv.norm();
  return angle > 0.0 ? Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix()
                     : Eigen::Matrix3d::Identity();
}

}  // namespace

Observation parse_observation(const std::string& text) {
  const auto eq = text.find('=');
  Observation o;
  bool ok = eq != std::string::npos && eq > 0;
  if (ok) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + eq, o.layer);
    ok = ec == std::errc() && end == text.data() + eq && o.layer >= 0;
  }
  const std::string verdict = ok ? text.substr(eq + 1) : "";
  if (verdict == "balanced") {
    o.balanced = true;
  } else if (verdict == "toppled") {
    o.balanced = false;
  } else {
    throw config::ConfigError("--observed '" + text +
                              "': expected LAYER=balanced or LAYER=toppled, e.g. 0=balanced");
  }
  return o;
}

SceneTruth::SceneTruth(const TrialConfig& config) : config_(config) {}

trace::TraceTruth SceneTruth::next(const ctl::ControllerInput& in,
                                   const ctl::ControllerDiagnostics& d) {
  if (d.layer != layer_) {
    // A new object at the table position, as the simulation adds each layer's.
    layer_ = d.layer;
    PayloadSpec spec = config_.scene.payload;
    if (layer_ >= 0 && layer_ < static_cast<int>(config_.trial.objects.size())) {
      const LayerObject& o = config_.trial.objects[static_cast<std::size_t>(layer_)];
      spec.mass_kg = o.mass_kg;
      spec.com_offset_block_m = o.com_offset_block_m;
    }
    mass_kg_ = spec.mass_kg;
    com_rest_base_ = resting_block_centre_base(config_.scene, spec) + spec.com_offset_block_m;
    gripped_ = false;
  }
  const Eigen::Matrix3d R = rotation(in.tcp_pose_base);
  const Eigen::Vector3d p = in.tcp_pose_base.head<3>();
  // Until the fingers have closed the block rests on the table; the last grasp row fixes it
  // in the tool.
  if (d.phase == ctl::Phase::kGrasp) {
    r_tool_ = R.transpose() * (com_rest_base_ - p);
    gripped_ = true;
  }
  trace::TraceTruth t;
  t.payload_mass_kg = mass_kg_;
  t.com_from_tcp_base_m =
      gripped_ ? Eigen::Vector3d(R * r_tool_) : Eigen::Vector3d(com_rest_base_ - p);
  t.payload_com_base_m = p + t.com_from_tcp_base_m;
  t.payload_held =
      ctl::phase_traits(d.phase).carrying && (d.faults & ctl::fault::kPayloadLost) == 0;
  return t;
}

TraceMetrics::TraceMetrics(const TrialConfig& config, const std::vector<Observation>& observed)
    : observed_(observed),
      metrics_(config.controller, config.scene.bar_center_xy_base_m.x()),
      scene_(config) {
  const int layers = config.controller.placement.layers;
  for (const auto& o : observed)
    if (o.layer >= layers)
      throw config::ConfigError("--observed " + std::to_string(o.layer) + "=...: the run has " +
                                std::to_string(layers) +
                                " layer(s) (controller.placement.layers), numbered from 0");
}

void TraceMetrics::add(const ctl::ControllerInput& in, const ctl::ControllerOutput& out,
                       const std::optional<trace::TraceTruth>& truth) {
  // The first row says whether the trace holds the simulation's truth.
  if (rows_ == 0) has_truth_ = truth.has_value();
  ++rows_;
  last_ = out;
  metrics_.add(out, in.tcp_pose_base.head<3>(),
               has_truth_ && truth ? *truth : scene_.next(in, out.diag));
}

TrialResult TraceMetrics::finish(const std::string& runner_stop) {
  TrialResult result;
  metrics_.clear_outcomes();
  for (const auto& o : observed_) metrics_.set_observed_outcome(o.layer, o.balanced);
  result.metrics = metrics_.finish();
  result.layers = metrics_.layers();
  if (!has_truth_) result.metrics.slip_rotation_deg = result.metrics.slip_translation_m = kNaN;

  ctl::StepStatus last = ctl::StepStatus::kOk;
  if (last_.diag.phase == ctl::Phase::kDone) last = ctl::StepStatus::kDone;
  if (last_.diag.faults != 0) last = ctl::StepStatus::kFault;
  result.status = trial_status(last, last_.diag);
  if (!runner_stop.empty() && last == ctl::StepStatus::kOk && runner_stop != "done")
    result.status = "stopped:" + runner_stop;
  result.control_steps = rows_;
  result.sim_time_s = last_.diag.time_s;
  return result;
}

TrialResult metrics_from_trace(trace::TraceReader& reader, const TrialConfig& config,
                               const std::vector<Observation>& observed,
                               const std::string& runner_stop) {
  TraceMetrics metrics(config, observed);
  const int layers = config.controller.placement.layers;
  while (reader.next()) {
    const ctl::ControllerOutput out = reader.output();
    if (out.diag.layer >= layers)
      throw config::ConfigError(reader.where() + " line " + std::to_string(reader.position().line) +
                                ", column layer: got " + std::to_string(out.diag.layer) +
                                ", expected a layer 0 to " + std::to_string(layers - 1) +
                                " (controller.placement.layers of its config)");
    metrics.add(reader.input(), out, reader.truth());
  }
  return metrics.finish(runner_stop);
}

void write_trial_files(const std::string& dir, const TrialResult& result, std::uint64_t seed,
                       int layers) {
  std::vector<std::string> header = {"index", "cell", "replicate", "seed", "status"};
  std::vector<std::string> row = {"0", "0", "0", std::to_string(seed), result.status};
  for (const auto& n : metric_names()) header.push_back(n);
  for (const auto& n : layer_metric_names(layers)) header.push_back(n);
  std::vector<double> values = metric_values(result.metrics);
  const auto layer_values = layer_metric_values(result.layers, layers);
  values.insert(values.end(), layer_values.begin(), layer_values.end());
  for (const double v : values) {
    std::string text;
    trace::append_double(text, v);
    row.push_back(text);
  }
  trace::write_text_atomic(dir + "/trials.csv",
                           trace::join_csv_line(header) + "\n" + trace::join_csv_line(row) + "\n");
  trace::write_json_atomic(dir + "/summary.json", summarize_folder(dir));
}

}  // namespace wabench::harness
