#pragma once
/// What the controller knows, for traces and metrics (never fed back into anything): one record
/// per estimator, each with one field list.
///
/// A record lists its fields once, in a visit(visitor, Fields<Record>{}) function found by ADL:
///   v("mass", &MassDiagnostics::mass_kg, "_kg", "mass estimate ... [kg]");
/// Each entry gives the column name stem, the member, the unit suffix and a one-line
/// description. A column is named stem + unit for a scalar, stem + "_x" + unit (y, z) for a Vec3
/// of base axes and stem + "0" + unit (1, 2) for an indexed one (Components::kIndexed); its
/// description is the entry's, plus " (x)" or " (0)" per component. The trace writer and
/// reader (robot/trace) and the trace table of results/README.md (checked by a test) all come
/// from these lists. Plain data, no allocation.

#include <cstdint>
#include <limits>

#include "controller/math.hpp"
#include "controller/phases.hpp"

namespace wabench::controller {

/// Tag naming a record whose field list visit() gives: visit(v, Fields<MassDiagnostics>{}).
template <typename Record>
struct Fields {};

/// How a vector field's components are named: base axes (_x, _y, _z) or indices (0, 1, 2).
enum class Components { kAxes, kIndexed };

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

/// The admittance (eqs. 1-3): reference, virtual state and the disturbance-free twin.
struct AdmittanceDiagnostics {
  Vec3 p_ref_base = Vec3::Zero();      ///< current reference [m]
  Vec3 p_virtual_base = Vec3::Zero();  ///< admittance state p_a [m]
  Vec3 v_virtual_base = Vec3::Zero();  ///< admittance state v_a [m/s]
  /// disturbance-free admittance (F = 0) plus the TCP motion the CoM window's designed
  /// excitation commands [m]
  Vec3 p_ideal_base = Vec3::Zero();
};

template <typename V>
void visit(V& v, Fields<AdmittanceDiagnostics>) {
  using D = AdmittanceDiagnostics;
  v("p_ref", &D::p_ref_base, "_m", "admittance reference p_ref, base");
  v("p_virtual", &D::p_virtual_base, "_m", "admittance state p_a, base");
  v("v_virtual", &D::v_virtual_base, "_m_per_s", "admittance state v_a, base");
  v("p_ideal", &D::p_ideal_base, "_m",
    "disturbance-free admittance trajectory (F = 0) plus the designed excitation's motion, base");
}

/// Wrench conditioning and the admittance input (eqs. 2, 9).
struct WrenchDiagnostics {
  Vec3 f_base = Vec3::Zero();               ///< conditioned force on the robot [N]
  Vec3 tau_tcp_base = Vec3::Zero();         ///< conditioned torque about the TCP [N m]
  Vec3 specific_force_base = Vec3::Zero();  ///< filtered a - g [m/s^2]
  Vec3 f_exc_base = Vec3::Zero();           ///< F_exc of eq. 9 [N]
  Vec3 f_adm_base = Vec3::Zero();           ///< admittance input F + F_exc [N]
};

template <typename V>
void visit(V& v, Fields<WrenchDiagnostics>) {
  using D = WrenchDiagnostics;
  v("f", &D::f_base, "_N", "conditioned force on the robot (tared, tool removed), base");
  v("tau_tcp", &D::tau_tcp_base, "_Nm", "conditioned torque about the TCP, base");
  v("specific_force", &D::specific_force_base, "_m_per_s2", "filtered a - g of the tool, base");
  v("f_exc", &D::f_exc_base, "_N", "F_exc of eq. 9, base");
  v("f_adm", &D::f_adm_base, "_N", "admittance input F + F_exc, base");
}

/// Mass estimation (eq. 8).
struct MassDiagnostics {
  double mass_kg = 0.0;    ///< current mass estimate (running, then locked)
  double spread_kg = 0.0;  ///< spread of the per-sample estimates
  double std_kg = 0.0;     ///< uncertainty of the mass estimate (drift since the tare, noise)
  int samples = 0;         ///< samples in the estimate
  bool locked = false;     ///< locked, compensation active
};

template <typename V>
void visit(V& v, Fields<MassDiagnostics>) {
  using D = MassDiagnostics;
  v("mass", &D::mass_kg, "_kg", "mass estimate (running in the window, then locked) [kg]");
  v("mass_spread", &D::spread_kg, "_kg", "spread of the per-sample mass estimates [kg]");
  v("mass_std", &D::std_kg, "_kg",
    "uncertainty of the locked mass (drift since the tare, noise) [kg]");
  v("mass_samples", &D::samples, "", "samples in the mass estimate");
  v("mass_locked", &D::locked, "", "mass locked and compensation active (0/1)");
}

/// CoM-offset estimation (eqs. 14-16) and the estimate eq. 17 uses.
struct ComDiagnostics {
  Vec3 batch_m = Vec3::Zero();     ///< running least-squares CoM offset (eq. 15) [m]
  Vec3 filtered_m = Vec3::Zero();  ///< filtered single-sample estimate [m]
  Vec3 sample_m = Vec3::Zero();    ///< single-sample estimate [m]
  /// Uncertainty of batch_m per base axis (controller.com.uncertainty) [m]; NaN on an axis an
  /// unobservable direction reaches.
  Vec3 std_m = Vec3::Zero();
  Vec3 singular_values = Vec3::Zero();         ///< of the stacked system A [N]
  double condition_number = 0.0;               ///< sigma_max / sigma_min of A
  int rank = 0;                                ///< observable directions of r
  Vec3 unobservable_direction = Vec3::Zero();  ///< least observable direction when rank < 3
  int samples = 0;                             ///< samples in the system
  bool locked = false;                         ///< estimate locked
  Vec3 used_m = Vec3::Zero();                  ///< estimate handed to eq. 17 [m]
};

template <typename V>
void visit(V& v, Fields<ComDiagnostics>) {
  using D = ComDiagnostics;
  v("com_batch", &D::batch_m, "_m",
    "running least-squares CoM offset r from the TCP, base (eq. 15)");
  v("com_filtered", &D::filtered_m, "_m", "filtered single-sample CoM estimate, base");
  v("com_sample", &D::sample_m, "_m", "single-sample CoM estimate (f x tau)/|f|^2, base");
  v("com_std", &D::std_m, "_m",
    "reported std of the CoM estimate per axis (controller.com.uncertainty), base; empty where "
    "an unobservable direction reaches the axis");
  v("com_sv", &D::singular_values, "_N", "singular values of A", Components::kIndexed);
  v("com_condition_number", &D::condition_number, "",
    "sigma_max / sigma_min of A (empty when infinite)");
  v("com_rank", &D::rank, "", "observable directions of r");
  v("com_unobservable", &D::unobservable_direction, "",
    "least observable direction when rank < 3, base (unit)");
  v("com_samples", &D::samples, "", "samples in the CoM system");
  v("com_locked", &D::locked, "", "CoM estimate locked (0/1)");
  v("com_used", &D::used_m, "_m", "CoM estimate handed to eq. 17, base");
}

/// Placement correction (eqs. 17-18).
struct PlacementDiagnostics {
  Vec3 place_cmd_base = Vec3::Zero();  ///< corrected place point of this layer [m]
};

template <typename V>
void visit(V& v, Fields<PlacementDiagnostics>) {
  v("place_cmd", &PlacementDiagnostics::place_cmd_base, "_m",
    "corrected place point of this layer (eqs. 17-18), base");
}

/// Slip of the payload in the grasp (SlipMonitor).
struct SlipDiagnostics {
  /// |low-passed f + m_hat s - its drift| where gross slip is checked, else NaN [N]; at the mass
  /// lock the largest over the lift.
  double residual_N = kNoValue;
  double residual_max_N = 0.0;   ///< largest residual_N so far this layer [N]
  double r_z_m = kNoValue;       ///< r_z of the creep window, from its first sample on [m]
  double r_z_std_m = kNoValue;   ///< its std (the fit's white noise and slip.r_z_model_std_m) [m]
  double tilt_deg = kNoValue;    ///< estimated turn of the payload in the grasp [deg]
  double detected_s = kNoValue;  ///< controller time slip was detected this layer [s]
};

template <typename V>
void visit(V& v, Fields<SlipDiagnostics>) {
  using D = SlipDiagnostics;
  v("slip_residual", &D::residual_N, "_N",
    "|low-passed f + m_hat s - its drift| where gross slip is checked (at the mass lock: the "
    "lift's largest), else empty [N]");
  v("slip_residual_max", &D::residual_max_N, "_N", "largest slip_residual_N so far this layer [N]");
  v("slip_r_z", &D::r_z_m, "_m", "r_z from the creep window's horizontal accelerations, base [m]");
  v("slip_r_z_std", &D::r_z_std_m, "_m", "its std at the window's end [m]");
  v("slip_tilt", &D::tilt_deg, "_deg", "estimated turn of the payload in the grasp [deg]");
  v("slip_detected", &D::detected_s, "_s",
    "controller time slip was detected this layer, else empty [s]");
}

/// Creep judged on r_z's change since the CoM lock (slip.creep_check excited).
struct CreepDiagnostics {
  double r_z_lock_m = kNoValue;        ///< r_z at the lock, from the CoM window's excitation [m]
  double r_z_lock_std_m = kNoValue;    ///< its white-noise std [m]
  double r_z_check_m = kNoValue;       ///< r_z of the check window above the pre-place point [m]
  double r_z_change_m = kNoValue;      ///< r_z_check - r_z_lock [m]
  double r_z_change_std_m = kNoValue;  ///< its std [m]
};

template <typename V>
void visit(V& v, Fields<CreepDiagnostics>) {
  using D = CreepDiagnostics;
  v("creep_r_z_lock", &D::r_z_lock_m, "_m",
    "r_z at the CoM lock under the excitation (sensor torque against -m_hat s), else empty [m]");
  v("creep_r_z_lock_std", &D::r_z_lock_std_m, "_m", "its white-noise std [m]");
  v("creep_r_z_check", &D::r_z_check_m, "_m",
    "r_z of the excited check window above the pre-place point, else empty [m]");
  v("creep_r_z_change", &D::r_z_change_m, "_m", "creep_r_z_check_m - creep_r_z_lock_m [m]");
  v("creep_r_z_change_std", &D::r_z_change_std_m, "_m", "its std [m]");
}

/// The grip force and the load it was chosen for (controller.gripper.grip_rule).
struct GripDiagnostics {
  double force_N = 0.0;                ///< grip force commanded [N]
  double load_weight_N = kNoValue;     ///< weight the staged lift measured [N]
  double load_torque_Nm = kNoValue;    ///< horizontal torque about the TCP it measured [N m]
  double required_force_N = kNoValue;  ///< force the last load asked for (lift, CoM lock) [N]
};

template <typename V>
void visit(V& v, Fields<GripDiagnostics>) {
  using D = GripDiagnostics;
  v("grip_force", &D::force_N, "_N", "grip force commanded [N]");
  v("grip_load_weight", &D::load_weight_N, "_N",
    "payload weight the staged lift measured, else empty [N]");
  v("grip_load_torque", &D::load_torque_Nm, "_Nm",
    "horizontal torque about the TCP the staged lift measured, else empty [N m]");
  v("grip_required_force", &D::required_force_N, "_N",
    "grip force the last measured load asked for (staged lift, then CoM lock), else empty [N]");
}

/// The sensor as the tare windows measured it (SensorCheck), sensor frame axes.
struct SensorDiagnostics {
  Vec3 force_noise_N = Vec3::Constant(kNoValue);    ///< white force noise per sample, last tare
  Vec3 torque_noise_Nm = Vec3::Constant(kNoValue);  ///< white torque noise per sample, last tare
  Vec3 force_drift_N_per_sqrt_s = Vec3::Constant(kNoValue);    ///< from successive tares
  Vec3 torque_drift_Nm_per_sqrt_s = Vec3::Constant(kNoValue);  ///< from successive tares
  std::uint32_t exceeded = 0;  ///< components above controller.sensor (sensor_component bits)
};

template <typename V>
void visit(V& v, Fields<SensorDiagnostics>) {
  using D = SensorDiagnostics;
  v("sensor_force_noise", &D::force_noise_N, "_N",
    "white force noise per raw sample the last tare window measured, sensor frame; empty before "
    "the first tare");
  v("sensor_torque_noise", &D::torque_noise_Nm, "_Nm",
    "white torque noise per raw sample the last tare window measured, sensor frame");
  v("sensor_force_drift", &D::force_drift_N_per_sqrt_s, "_N_per_sqrt_s",
    "force drift rate from the bias changes between successive tares, sensor frame; empty "
    "before the second tare");
  v("sensor_torque_drift", &D::torque_drift_Nm_per_sqrt_s, "_Nm_per_sqrt_s",
    "torque drift rate from the bias changes between successive tares, sensor frame");
  v("sensor_exceeded", &D::exceeded, "",
    "components measured above controller.sensor: bits 0-5 white noise of fx fy fz tx ty tz, "
    "bits 6-11 their drift");
}

/// The task's state and the cycle's timing, then one record per estimator.
struct ControllerDiagnostics {
  static constexpr double NaN = kNoValue;
  Phase phase = Phase::kStartupTare;
  int layer = 0;               ///< n of eq. 18
  std::uint32_t faults = 0;    ///< controller::fault bits
  std::uint32_t warnings = 0;  ///< controller::warning bits
  double time_s = 0.0;         ///< controller time: periods stepped x period [s]
  int periods_this_step = 0;   ///< control periods the last step advanced (1: none missed)
  long missed_periods = 0;     ///< periods missed since reset() (sum of periods_this_step - 1)
  AdmittanceDiagnostics admittance;
  WrenchDiagnostics wrench;
  MassDiagnostics mass;
  ComDiagnostics com;
  PlacementDiagnostics placement;
  SlipDiagnostics slip;
  SensorDiagnostics sensor;
  GripDiagnostics grip;
  CreepDiagnostics creep;
};

/// The status fields; a trace places each where its schema says (periods_this_step and
/// missed_periods are the runner's, not traced).
template <typename V>
void visit(V& v, Fields<ControllerDiagnostics>) {
  using D = ControllerDiagnostics;
  v("time", &D::time_s, "_s", "controller time, sum of dt [s]");
  v("phase_id", &D::phase, "", "task phase number (controller::Phase)");
  v("layer", &D::layer, "", "stacking layer n of eq. 18");
  v("faults", &D::faults, "", "fault bits (controller::fault)");
  v("warnings", &D::warnings, "", "warning bits (controller::warning)");
  v("periods_this_step", &D::periods_this_step, "",
    "control periods the last step advanced (1: none missed)");
  v("missed_periods", &D::missed_periods, "", "control periods missed since reset()");
}

/// The estimator records in trace order: visit_records(v) calls v(&ControllerDiagnostics::r,
/// Fields<R>{}) for each.
template <typename V>
void visit_records(V& v) {
  using D = ControllerDiagnostics;
  v(&D::admittance, Fields<AdmittanceDiagnostics>{});
  v(&D::wrench, Fields<WrenchDiagnostics>{});
  v(&D::mass, Fields<MassDiagnostics>{});
  v(&D::com, Fields<ComDiagnostics>{});
  v(&D::placement, Fields<PlacementDiagnostics>{});
  v(&D::slip, Fields<SlipDiagnostics>{});
  v(&D::sensor, Fields<SensorDiagnostics>{});
  v(&D::grip, Fields<GripDiagnostics>{});
  v(&D::creep, Fields<CreepDiagnostics>{});
}

}  // namespace wabench::controller
