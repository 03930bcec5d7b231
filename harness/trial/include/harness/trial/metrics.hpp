#pragma once
/// The paper's metrics of one trial, accumulated step by step from the controller's output, the
/// measured TCP and the simulator's ground truth. Definitions (SI units, unit as name suffix):
///
/// - mass_error_kg: locked m_hat minus the true mass (layer 0).
/// - com_error_x_m, com_error_y_m, com_error_norm_m: r_hat handed to eq. 17 minus the true r
///   (base axes, from the TCP), and the horizontal norm (layer 0).
/// - com_x_rmse_m: rms of (running CoM estimate x - true r_x) from the start of the CoM window
///   to the end of the gripping interval (the release) - the paper's 3.5 mm (layer 0).
/// - tcp_x_rmse_m: rms of (TCP x - ideal disturbance-free admittance x, the designed
///   excitation's motion included) over the same interval - the paper's 1.2 mm.
/// - correction_command_error_m: horizontal distance between the commanded release point and
///   the ideal corrected one p_place - r_xy (true r) - Table 1's 2.73 mm.
/// - release_error_m: actual TCP at release vs the ideal corrected point - 3.38 mm.
/// - execution_error_m: actual TCP at release vs the commanded release point - 1.03 mm.
/// - release_com_to_line_m: |x| distance of the object's true CoM from the equilibrium line
///   (the bar's centre line) at the moment of release.
/// - placed_com_to_line_m: the same after settling; NaN unless balanced.
/// - balanced: 1 if every layer rests on the support after settling (decided by the physics, or
///   observed on the robot; NaN where a layer has no verdict).
/// - released_on_contact: 1 if a layer was released where the support stopped it short of its
///   place point (task.release_on_contact), e.g. a payload sagging without compensation.
/// - transport_sag_m: largest downward deviation of the TCP below the ideal admittance
///   trajectory during transport (after the estimation windows, up to the release).
/// - slip_rotation_deg, slip_translation_m: largest payload motion in the grasp while held
///   (lift to release).
/// - slip_rotation_after_lock_deg: largest turn in the grasp after the CoM lock, while held (a
///   turn before the lock is in the estimate; NaN without a lock).
/// - com_condition_number: of the CoM system at its lock (layer 0; NaN if infinite).
/// - com_std_x_m, com_std_y_m: the std the controller reports for r_hat_x, r_hat_y at its lock
///   (layer 0; NaN where it reports none: an unobservable direction reaches the axis).
/// - com_rank: observable directions of r at the lock (layer 0).
/// - com_z_score_x, com_z_score_y: com_error / com_std per axis (NaN without a std).
/// - com_estimate_z_m, com_std_z_m, com_error_z_m, com_z_score_z: r_z as estimated at the lock
///   (layer 0; placement stays horizontal, eqs. 17-18), its reported std and its error; NaN where
///   r_z is unobservable (no excitation: rank 2 along gravity).
/// - com_window_s: the CoM window's samples times the control period (layer 0).
/// - slip_detected: 1 if the controller saw the payload slip (warning or fault payload_slipping,
///   layer 0), from the wrench alone; compare with slip_rotation_deg.
/// - slip_detected_s: controller time it did (NaN if it did not).
/// - slip_tilt_estimate_deg: the payload's turn in the grasp it estimated in the creep window
///   (NaN if it never got there).
/// - slip_residual_max_N: largest |low-passed f + m_hat s - drift| where gross slip is checked.
/// - creep_r_z_change_m, creep_r_z_change_std_m: r_z's change from the CoM lock to the excited
///   check window and its std (slip.creep_check excited, layer 0; NaN without the check).
/// - grip_force_N: largest grip force commanded (layer 0; gripper.grip_rule).
/// - grip_required_force_N: the force its last measured load asked for (staged lift, then CoM
///   lock; NaN with grip_rule fixed), also where above the gripper's maximum (grip_insufficient).
/// - sensor_noisier: 1 if the controller warned sensor_noisier_than_configured (any layer).
/// - sensor_exceeded_bits: the components it named (controller/sensor_check.hpp: bits 0-5 white
///   noise of fx fy fz tx ty tz, bits 6-11 their drift).

#include <limits>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::harness {

/// Per layer (the paper's Table 2): CoM x relative to the TCP.
struct LayerResult {
  double actual_com_x_m = 0.0;       ///< true r_x
  double estimated_com_x_m = 0.0;    ///< r_hat_x used by eq. 17
  double implemented_com_x_m = 0.0;  ///< x_nominal - x_TCP_at_release
  double release_com_to_line_m = 0.0;
  double placed_com_to_line_m = 0.0;  ///< NaN unless balanced
  bool balanced = false;
  bool released = false;
  /// A verdict exists (the physics', or one observed on the robot); false: balanced and the
  /// placed CoM are unknown (empty columns).
  bool observed = true;
};

/// One trial's metrics (definitions above); the columns of trials.csv, in the order of visit().
struct TrialMetricsRow {
  double mass_error_kg = 0.0;
  double com_error_x_m = 0.0;
  double com_error_y_m = 0.0;
  double com_error_norm_m = 0.0;
  double com_x_rmse_m = 0.0;
  double tcp_x_rmse_m = 0.0;
  double correction_command_error_m = 0.0;
  double release_error_m = 0.0;
  double execution_error_m = 0.0;
  double release_com_to_line_m = 0.0;
  double placed_com_to_line_m = 0.0;
  double balanced = 0.0;
  double released_on_contact = 0.0;
  double transport_sag_m = 0.0;
  double slip_rotation_deg = 0.0;
  double slip_translation_m = 0.0;
  double slip_rotation_after_lock_deg = 0.0;
  double com_condition_number = 0.0;
  double com_std_x_m = 0.0;
  double com_std_y_m = 0.0;
  double com_rank = 0.0;
  double com_z_score_x = 0.0;
  double com_z_score_y = 0.0;
  double com_estimate_z_m = 0.0;
  double com_std_z_m = 0.0;
  double com_error_z_m = 0.0;
  double com_z_score_z = 0.0;
  double com_window_s = 0.0;
  double slip_detected = 0.0;
  double slip_detected_s = 0.0;
  double slip_tilt_estimate_deg = 0.0;
  double slip_residual_max_N = 0.0;
  double creep_r_z_change_m = 0.0;
  double creep_r_z_change_std_m = 0.0;
  double grip_force_N = 0.0;
  double grip_required_force_N = 0.0;
  double sensor_noisier = 0.0;
  double sensor_exceeded_bits = 0.0;
  double duration_s = 0.0;
};

/// The field list of TrialMetricsRow: v(name, member) per column, in file order. The column
/// names and the values both come from it.
template <typename V>
void visit(V& v, TrialMetricsRow& r) {
  v("mass_error_kg", r.mass_error_kg);
  v("com_error_x_m", r.com_error_x_m);
  v("com_error_y_m", r.com_error_y_m);
  v("com_error_norm_m", r.com_error_norm_m);
  v("com_x_rmse_m", r.com_x_rmse_m);
  v("tcp_x_rmse_m", r.tcp_x_rmse_m);
  v("correction_command_error_m", r.correction_command_error_m);
  v("release_error_m", r.release_error_m);
  v("execution_error_m", r.execution_error_m);
  v("release_com_to_line_m", r.release_com_to_line_m);
  v("placed_com_to_line_m", r.placed_com_to_line_m);
  v("balanced", r.balanced);
  v("released_on_contact", r.released_on_contact);
  v("transport_sag_m", r.transport_sag_m);
  v("slip_rotation_deg", r.slip_rotation_deg);
  v("slip_translation_m", r.slip_translation_m);
  v("slip_rotation_after_lock_deg", r.slip_rotation_after_lock_deg);
  v("com_condition_number", r.com_condition_number);
  v("com_std_x_m", r.com_std_x_m);
  v("com_std_y_m", r.com_std_y_m);
  v("com_rank", r.com_rank);
  v("com_z_score_x", r.com_z_score_x);
  v("com_z_score_y", r.com_z_score_y);
  v("com_estimate_z_m", r.com_estimate_z_m);
  v("com_std_z_m", r.com_std_z_m);
  v("com_error_z_m", r.com_error_z_m);
  v("com_z_score_z", r.com_z_score_z);
  v("com_window_s", r.com_window_s);
  v("slip_detected", r.slip_detected);
  v("slip_detected_s", r.slip_detected_s);
  v("slip_tilt_estimate_deg", r.slip_tilt_estimate_deg);
  v("slip_residual_max_N", r.slip_residual_max_N);
  v("creep_r_z_change_m", r.creep_r_z_change_m);
  v("creep_r_z_change_std_m", r.creep_r_z_change_std_m);
  v("grip_force_N", r.grip_force_N);
  v("grip_required_force_N", r.grip_required_force_N);
  v("sensor_noisier", r.sensor_noisier);
  v("sensor_exceeded_bits", r.sensor_exceeded_bits);
  v("duration_s", r.duration_s);
}

/// Column names of TrialMetricsRow, in order, and its values in the same order (both visit()).
const std::vector<std::string>& metric_names();
std::vector<double> metric_values(const TrialMetricsRow& row);

/// Per-layer columns (the paper's Table 2) for layers n = 0 .. layers-1, four each:
/// layer<n>_actual_com_x_m, layer<n>_estimated_com_x_m, layer<n>_implemented_com_x_m,
/// layer<n>_balanced. A sweep sizes them by its largest layer count; a trial with fewer layers
/// leaves the rest NaN (empty in the CSV); a layer never released has NaN CoM and balanced 0.
std::vector<std::string> layer_metric_names(int layers);
std::vector<double> layer_metric_values(const std::vector<LayerResult>& results, int layers);

class TrialMetrics {
 public:
  /// equilibrium_line_x_m: base x of the support's centre line.
  TrialMetrics(const controller::ControllerParams& params, double equilibrium_line_x_m);

  /// One control step: what the controller output, where the TCP is, the ground truth.
  void add(const controller::ControllerOutput& out, const controller::Vec3& p_tcp_base,
           const trace::TraceTruth& truth);

  /// After settling: whether layer n rests on the support, and where its CoM ended (base x).
  void set_outcome(int layer, bool balanced, double placed_com_x_base_m);
  /// A recorded run without a physics verdict: every layer's outcome unknown until observed.
  void clear_outcomes();
  /// A verdict observed on the robot: a balanced layer is taken to rest where it was released
  /// (its placed CoM is its CoM at release).
  void set_observed_outcome(int layer, bool balanced);

  const std::vector<LayerResult>& layers() const { return layers_; }
  TrialMetricsRow finish() const;

 private:
  controller::ControllerParams params_;
  bool released_on_contact_ = false;
  double line_x_m_;
  controller::Phase last_phase_ = controller::Phase::kStartupTare;
  std::vector<LayerResult> layers_;
  // layer 0 quantities
  double true_mass_kg_ = 0.0;
  controller::Vec3 true_r_ = controller::Vec3::Zero();
  double mass_hat_kg_ = 0.0;
  controller::Vec3 r_hat_ = controller::Vec3::Zero();
  double condition_ = 0.0;
  controller::Vec3 com_std_ = controller::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  int com_rank_ = 0;
  int com_samples_ = 0;
  controller::Vec3 place_cmd_ = controller::Vec3::Zero();
  controller::Vec3 release_tcp_ = controller::Vec3::Zero();
  bool released0_ = false;
  bool in_interval_ = false;
  double com_se_sum_ = 0.0;
  double tcp_se_sum_ = 0.0;
  int interval_samples_ = 0;
  double sag_m_ = 0.0;
  double slip_rotation_deg_ = 0.0;
  double slip_translation_m_ = 0.0;
  double slip_rotation_after_lock_deg_ = std::numeric_limits<double>::quiet_NaN();
  bool slip_detected_ = false;
  double slip_detected_s_ = std::numeric_limits<double>::quiet_NaN();
  double slip_tilt_estimate_deg_ = std::numeric_limits<double>::quiet_NaN();
  double creep_r_z_change_m_ = std::numeric_limits<double>::quiet_NaN();
  double creep_r_z_change_std_m_ = std::numeric_limits<double>::quiet_NaN();
  double slip_residual_max_N_ = 0.0;
  std::uint32_t sensor_exceeded_ = 0;
  double grip_force_N_ = 0.0;
  double grip_required_force_N_ = std::numeric_limits<double>::quiet_NaN();
  double duration_s_ = 0.0;
};

}  // namespace wabench::harness
