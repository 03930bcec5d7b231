#pragma once
/// One closed-loop pick-and-place trial: the controller library against the Bullet world at the
/// control rate (500 Hz), seeing only the sensor model's output; the ground truth goes to the
/// metrics and the trace only.

#include <array>
#include <string>

#include "controller/controller.hpp"
#include "harness/trial/metrics.hpp"
#include "harness/trial/trial_config.hpp"

namespace wabench::harness {

struct TrialResult {
  /// ok, payload_dropped, payload_slipping, timeout, grip_insufficient, estimate_unobservable,
  /// fault:<bits>
  std::string status = "ok";
  TrialMetricsRow metrics{};
  std::vector<LayerResult> layers;
  double sim_time_s = 0.0;
  long physics_steps = 0;
  long control_steps = 0;
  /// Wall time per task phase (controller step, command, physics; trace writing included), and
  /// the settling after the task [s], for profiles.
  std::array<double, controller::kPhaseCount> phase_wall_s{};
  std::array<long, controller::kPhaseCount> phase_steps{};  ///< control steps per phase
  double settle_wall_s = 0.0;
};

/// The status of a trial whose controller's last step returned `last` with diagnostics d:
/// ok, payload_dropped, payload_slipping, timeout (not done, or a segment timed out),
/// grip_insufficient (set down where picked), estimate_unobservable, fault:<names>.
std::string trial_status(controller::StepStatus last, const controller::ControllerDiagnostics& d);

/// Runs the trial; writes the 500 Hz trace to trace_path unless it is empty. Throws
/// std::invalid_argument for a config the world cannot build.
TrialResult run_trial(const TrialConfig& config, const std::string& trace_path = "");

/// The same loop driving `controller` in place of the task's (e.g. the tool identification,
/// controller/tool_identification.hpp); the metrics are the task's, empty where it did none.
TrialResult run_trial(const TrialConfig& config, controller::CycleController& controller,
                      const std::string& trace_path = "");

}  // namespace wabench::harness
