#include "controller/controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "bit_names.hpp"

namespace wabench::controller {
namespace {

constexpr double kPayloadLostDebounce_s = 0.1;
constexpr double kMinPayloadForLossCheck_kg = 0.05;
constexpr double kHorizontalUnobservable = 0.1;  // |u_xy| above this: a horizontal blind spot
constexpr double kLiftRecord_s = 3.0;  // the staged lift's samples kept for its slip check

// Variance of a drifting bias averaged over a window of length w starting `gap` after a tare
// window of length t ended, less the tare's own average: the random walk's variance rate times
// gap + w / 3 + t / 3.
double drift_since_tare_var(double rate, double gap_s, double window_s, double tare_s) {
  return rate * rate * (std::max(0.0, gap_s) + window_s / 3.0 + tare_s / 3.0);
}

const ControllerParams& validated(const ControllerParams& params) {
  params.validate();
  return params;
}

}  // namespace

bool input_is_finite(const ControllerInput& in) {
  return std::isfinite(in.timestamp_s) && in.q_rad.allFinite() && in.qd_rad_per_s.allFinite() &&
         in.tcp_pose_base.allFinite() && in.tcp_speed_base.allFinite() &&
         in.ft_raw_wrench.allFinite() && in.tool_accelerometer_m_per_s2.allFinite() &&
         std::isfinite(in.gripper.width_m);
}

int period_count(double dt, const SafetyParams& safety) {
  const double period = safety.nominal_period_s;
  if (!std::isfinite(dt) || dt <= 0.0) return 0;
  const double k = std::round(dt / period);
  // 1e-9: max_period_s / period of e.g. 0.02 / 0.002 is 10 up to rounding.
  if (k < 1.0 || k > safety.max_period_s / period + 1e-9) return 0;
  if (std::abs(dt - k * period) > kPeriodTolerance * period) return 0;
  return static_cast<int>(k);
}

std::string describe_faults(std::uint32_t faults) {
  static const char* const kNames[] = {"non_finite_input", "bad_period",   "force_limit",
                                       "segment_timeout",  "grasp_failed", "release_failed",
                                       "payload_lost",     "mass_invalid", "payload_slipping"};
  return join_bits(faults, kNames, 9);
}

std::string describe_warnings(std::uint32_t warnings) {
  static const char* const kNames[] = {
      "com_unobservable",          "correction_clamped",
      "settled_outside_tolerance", "speed_limited",
      "released_on_contact",       "com_poorly_observed",
      "payload_slipping",          "sensor_noisier_than_configured",
      "grip_insufficient"};
  return join_bits(warnings, kNames, 9);
}

WrenchAwareController::WrenchAwareController(const ControllerParams& params)
    : params_(validated(params)),
      admittance_(params.admittance, params.safety.nominal_period_s),
      ideal_(params.admittance, params.safety.nominal_period_s),
      conditioner_(params.conditioning, params.tool, params.safety.nominal_period_s),
      mass_estimator_(params.mass),
      filter_correlation_(1.0 / butterworth_noise_gain(params.conditioning.filter_cutoff_Hz,
                                                       params.safety.nominal_period_s)),
      // The lift: one sample per step from the mass window's start to its lock, or of the staged
      // lift's first kLiftRecord_s and load window (the weight comes on in its first millimetres).
      slip_(params.slip, params.conditioning.gravity_base_m_per_s2, filter_correlation_,
            params.sensor.force_noise_std_N,
            static_cast<int>(std::ceil(std::max(params.mass.delay_s + params.mass.window_s,
                                                kLiftRecord_s + params.gripper.load_window_s +
                                                    params.gripper.regrip_settle_s) /
                                       params.safety.nominal_period_s)) +
                2),
      sensor_check_(params.sensor, params.sensor.use_measured, 1 + params.placement.layers) {}

Vec3 WrenchAwareController::up_unit() const {
  return -params_.conditioning.gravity_base_m_per_s2.normalized();
}

double WrenchAwareController::payload_weight_N() const {
  return mass_.mass_kg * params_.conditioning.gravity_base_m_per_s2.norm();
}

bool WrenchAwareController::payload_force_vanished(const Vec3& f_base) const {
  return f_base.norm() < params_.task.payload_lost_fraction * payload_weight_N();
}

SlipMonitor::Sample WrenchAwareController::slip_sample(const ConditionedWrench& cw,
                                                       const Vec3& force_residual,
                                                       double dt) const {
  SlipMonitor::Sample s;
  s.f_base = cw.f_base;
  s.tau_tcp_base = cw.tau_tcp_base;
  s.force_residual = force_residual;
  s.mass_kg = mass_.mass_kg;
  s.mass_locked = mass_locked_;
  s.payload_held = !payload_force_vanished(cw.f_base);
  s.tare_force_noise_N = conditioner_.tare_force_noise_N();
  s.com_used_m = com_used_;
  s.specific_force_base = cw.specific_force_base;
  s.lever_base = cw.lever_base;
  s.time_s = time_s_;
  s.dt = dt;
  return s;
}

bool WrenchAwareController::apply(const SlipMonitor::Event& e) {
  if (e.creep) warnings_ |= warning::kPayloadSlipping;
  if (e.slipping) {
    raise(fault::kPayloadSlipping);
    return true;
  }
  if (!e.level) return false;
  R_target_base_ = e.turn_back_base * R_target_base_;
  com_used_ = e.com_levelled_m;
  const auto place =
      corrected_placement(params_.task.waypoints.place_m, com_used_, layer_, params_.placement);
  if (place.clamped) warnings_ |= warning::kCorrectionClamped;
  place_cmd_ = place.p_cmd_base;
  return false;
}

void WrenchAwareController::reset() {
  initialized_ = false;
  missed_periods_ = 0;
  periods_this_step_ = 0;
  faults_ = 0;
  warnings_ = 0;
}

void WrenchAwareController::raise(std::uint32_t fault_bits) {
  faults_ |= fault_bits;
  phase_ = Phase::kFault;
}

void WrenchAwareController::enter(Phase phase) {
  phase_ = phase;
  segment_ = Segment{};  // its anchor is set below, once the reference is
  const PhaseTraits& traits = phase_traits(phase);
  if (traits.removes_tracked_drift && free_drift_primed_ &&
      params_.conditioning.drift_tracking_time_constant_s > 0.0) {
    remove_force_bias(free_drift_);
  }
  free_drift_primed_ = false;
  const auto& w = params_.task.waypoints;
  switch (traits.reference) {
    case Reference::kKeep:
      break;
    case Reference::kHere:
      // Hold where the segment ended: converging the last millimetre with the fingers on the
      // object would push it along (into the table at the grasp, off the bar at the release).
      p_ref_ = p_tcp_;
      admittance_.reset(p_tcp_);
      break;
    case Reference::kStart:
      p_ref_ = w.start_m;
      break;
    case Reference::kApproach:
      p_ref_ = w.approach_m;
      break;
    case Reference::kGrasp:
      p_ref_ = w.grasp_m;
      break;
    case Reference::kMeasurement:
      p_ref_ = w.measurement_m;
      break;
    case Reference::kCorrectedPrePlace:
      p_ref_ = pre_place_cmd_;
      break;
    case Reference::kCorrectedPlace:
      p_ref_ = place_cmd_;
      break;
    case Reference::kAbovePrePlace:
      p_ref_ = pre_place_cmd_ + params_.slip.check_height_m * up_unit();
      break;
    case Reference::kAboveRelease:
      p_ref_ = place_cmd_ + Vec3(0.0, 0.0, params_.task.retreat_lift_m);
      break;
    case Reference::kRetreat:
      p_ref_ = w.retreat_m;
      break;
    case Reference::kLiftClear:
      p_ref_ = p_pick_ + params_.gripper.lift_clear_m * up_unit();
      break;
    case Reference::kAbovePick:
      p_ref_ = p_pick_ + (w.approach_m - w.grasp_m).dot(up_unit()) * up_unit();
      break;
    case Reference::kPick:
      p_ref_ = p_pick_;
      break;
  }
  segment_.settle_anchor = admittance_.position();
}

void WrenchAwareController::remove_force_bias(const Vec3& bias_base) {
  conditioner_.add_force_bias(bias_base);
  // The gross-slip residual's filters hold f + m_hat s as it was: they move with the force.
  slip_.remove_force_bias(bias_base);
}

void WrenchAwareController::track_free_drift(const Vec3& residual_base, double dt) {
  const double tc = params_.conditioning.drift_tracking_time_constant_s;
  if (!free_drift_primed_) {
    free_drift_ = residual_base;
    free_drift_primed_ = true;
  }
  free_drift_ += (dt / (tc + dt)) * (residual_base - free_drift_);
}

bool WrenchAwareController::reached_reference() {
  const Reach reach = phase_traits(phase_).reach;
  if (reach == Reach::kNone) return false;
  return reached(reach == Reach::kFine ? params_.task.fine_tolerance_m
                                       : params_.task.via_tolerance_m);
}

bool WrenchAwareController::reached(double tolerance_m) {
  if ((p_tcp_ - p_ref_).norm() < tolerance_m) return true;
  if (segment_.settle_timer_s >= params_.task.settle_time_s || segment_.settled_by_window) {
    warnings_ |= warning::kSettledOutsideTolerance;
    return true;
  }
  return false;
}

// A support pushing the payload up before the place point (a sagging payload, a support higher
// than planned): pressing on makes the admittance bounce on it, so the object is released there.
bool WrenchAwareController::support_contact(const Vec3& excess_force_base, double dt) {
  const TaskParams& task = params_.task;
  if (!task.release_on_contact) return false;
  const Vec3 up = -params_.conditioning.gravity_base_m_per_s2.normalized();
  segment_.contact_timer_s =
      excess_force_base.dot(up) > task.contact_force_N ? segment_.contact_timer_s + dt : 0.0;
  return segment_.contact_timer_s >= task.contact_time_s;
}

bool WrenchAwareController::released_on_support(const Vec3& excess_force_base, double dt) {
  if (!support_contact(excess_force_base, dt)) return false;
  warnings_ |= warning::kReleasedOnContact;
  begin_release();
  return true;
}

void WrenchAwareController::begin_release() {
  gripper_close_ = false;
  mass_locked_ = false;
  compensation_gain_ = 0.0;
  enter(Phase::kRelease);
}

ComNoiseModel WrenchAwareController::com_noise_model() const {
  ComNoiseModel m;
  if (params_.com.uncertainty == ComUncertainty::kWhiteNoise) {
    m.white_std_Nm = params_.com.torque_noise_floor_Nm;
    return m;
  }
  const SensorNoiseParams& sn = sensor_check_.effective();
  // The torque about the TCP carries the sensor's torque noise and its force noise times the
  // lever it was moved by. With the window's force bias removed (com.remove_force_drift) the
  // lever term's mean over the window goes with it (ComNoiseModel::lever_std_Nm): force noise of
  // 3.5 N then moves r_y by 0.4 mm, where 3.5 N x 0.2 m taken as torque noise would be 2.6 mm.
  const double lever_m = com_accumulator_.mean_lever().norm();
  const double lever_noise_Nm = lever_m * sn.force_noise_std_N;
  if (params_.com.remove_force_drift) {
    m.white_std_Nm = sn.torque_noise_std_Nm;
    m.lever_std_Nm = lever_noise_Nm;
  } else {
    m.white_std_Nm = std::hypot(sn.torque_noise_std_Nm, lever_noise_Nm);
  }
  m.filter_correlation = filter_correlation_;
  const double window_s = com_window_start_s_ >= 0.0 ? time_s_ - com_window_start_s_ : 0.0;
  // A torque bias constant over the window: the drift since the tare, and the tare's own error
  // (its mean over tare_samples_ of white noise).
  m.torque_bias_std_Nm =
      std::sqrt(drift_since_tare_var(sn.torque_drift_Nm_per_sqrt_s,
                                     com_window_start_s_ - tare_end_s_, window_s, tare_length_s_) +
                tare_mean_var(sn.torque_noise_std_Nm));
  return m;
}

double WrenchAwareController::tare_mean_var(double white_std) const {
  const double samples = std::max(1.0, tare_length_s_ / params_.safety.nominal_period_s);
  return white_std * white_std / samples;
}

// The mass error rescales r: r_hat = r m / m_hat (the window's forces are m_hat s), so it adds
// (std_m / m_hat)^2 r r^T; the joint fit has it in its bias prior.
Mat3 WrenchAwareController::com_covariance() const {
  Mat3 c = com_.covariance_m2;
  if (params_.com.uncertainty == ComUncertainty::kCalibrated && !joint_torque_bias() &&
      mass_.mass_kg > 0.0) {
    const double k = mass_std_kg_ / mass_.mass_kg;
    c += k * k * com_.r_m * com_.r_m.transpose();
  }
  return c;
}

void WrenchAwareController::lock_com() {
  const ComParams& cp = params_.com;
  // Twice: the mass error's torque in the bias prior is the estimate's own.
  com_ = solve_window();
  if (joint_torque_bias()) com_ = solve_window();
  com_locked_ = true;
  const double window_mass_kg = mass_.mass_kg;
  if (params_.mass.motion_refine) {
    const WindowMass wm = window_mass();
    mass_.mass_kg = wm.mass_kg;
    mass_std_kg_ = wm.std_kg;
  }
  if (excited_creep_check()) {
    slip_.lock_reference(com_.r_m, conditioner_.last().lever_base,
                         params_.mass.motion_refine ? window_mass_kg / mass_.mass_kg : 1.0);
  }
  if (cp.remove_force_drift) remove_force_bias(window_force_bias(mass_.mass_kg));
  const bool horizontal_blind =
      com_.rank <= 1 ||
      (com_.rank == 2 && com_.unobservable_direction.head<2>().norm() > kHorizontalUnobservable);
  if (horizontal_blind) warnings_ |= warning::kComUnobservable;
  const Vec3 std_m = axis_std(com_covariance(), com_);
  if (!horizontal_blind && (std_m.x() > cp.max_std_m || std_m.y() > cp.max_std_m))
    warnings_ |= warning::kComPoorlyObserved;
  com_used_ = cp.placement_source == ComEstimateSource::kBatch ? com_.r_m : com_filtered_;
  const auto pre =
      corrected_placement(params_.task.waypoints.pre_place_m, com_used_, layer_, params_.placement);
  const auto place =
      corrected_placement(params_.task.waypoints.place_m, com_used_, layer_, params_.placement);
  if (pre.clamped || place.clamped) warnings_ |= warning::kCorrectionClamped;
  pre_place_cmd_ = pre.p_cmd_base;
  place_cmd_ = place.p_cmd_base;
  if (params_.gripper.grip_rule == GripRule::kMeasuredLoad) {
    // What m_hat and r_hat ask of the grip: the weight, and its torque about the grasp.
    const double weight_N = mass_.mass_kg * params_.conditioning.gravity_base_m_per_s2.norm();
    grip_for_load(weight_N, weight_N * normal_part(com_.r_m, up_unit()).norm());
  }
}

// The tare windows (startup, and before the grasp): still for tare_window_s, then the tare.
void WrenchAwareController::tare_step(double tcp_speed, double dt) {
  if (!tare_running_) {
    conditioner_.begin_tare();
    tare_running_ = true;
  }
  if (tcp_speed > params_.conditioning.still_speed_m_per_s) {
    conditioner_.begin_tare();  // moved: start the still window again
    segment_.tare_still_s = 0.0;
    return;
  }
  conditioner_.add_tare_sample();
  segment_.tare_still_s += dt;
  if (segment_.tare_still_s >= params_.conditioning.tare_window_s) {
    conditioner_.finish_tare();
    tare_running_ = false;
    tare_end_s_ = time_s_;
    tare_length_s_ = segment_.tare_still_s;
    sensor_check_.add_tare(conditioner_.last_tare(), tare_end_s_, tare_length_s_);
    if (sensor_check_.exceeded() != 0) warnings_ |= warning::kSensorNoisierThanConfigured;
    if (phase_ == Phase::kStartupTare) {
      enter(Phase::kToStart);
    } else {
      gripper_close_ = true;
      enter(Phase::kGrasp);
    }
  }
}

void WrenchAwareController::grasp_step(const GripperState& gripper, double dt) {
  const auto& grip = params_.gripper;
  if (gripper.object_detected && !gripper.moving) {
    segment_.fingers_settled_s += dt;
    if (segment_.fingers_settled_s >= grip.grasp_settle_s) {
      mass_estimator_.reset();
      p_pick_ = p_tcp_;
      enter(grip.grip_rule == GripRule::kMeasuredLoad ? Phase::kLiftClear : Phase::kMassWindow);
    }
  } else if (segment_.time_s > grip.grasp_timeout_s) {
    raise(fault::kGraspFailed);
  }
}

// Eq. 8 over the mass window, then its lock, its uncertainty and the lift's slip check.
void WrenchAwareController::mass_window_step(const ConditionedWrench& cw,
                                             const Vec3& force_residual, double dt) {
  const auto& mp = params_.mass;
  slip_.record_lift(cw.f_base, cw.specific_force_base, dt);
  if (segment_.time_s >= mp.delay_s) add_mass_sample(cw);
  if (segment_.time_s >= mp.delay_s + mp.window_s) {
    if (!lock_mass()) return;
    if (slip_.lift_slipped(slip_sample(cw, force_residual, dt))) {
      raise(fault::kPayloadSlipping);
      return;
    }
    enter(Phase::kComWindow);
  }
}

void WrenchAwareController::add_mass_sample(const ConditionedWrench& cw) {
  if (mass_estimator_.add(cw.f_base, cw.specific_force_base) && mass_.samples == 0)
    mass_window_start_s_ = time_s_;
  mass_ = mass_estimator_.estimate();
}

bool WrenchAwareController::lock_mass() {
  if (!mass_.valid || !(mass_.mass_kg > 0.0)) {
    raise(fault::kMassInvalid);
    return false;
  }
  mass_locked_ = true;
  // Its error: the force drift since the tare along gravity, the tare's own error and the
  // window's white noise.
  const SensorNoiseParams& sn = sensor_check_.effective();
  const double window_s = time_s_ - mass_window_start_s_;
  const double force_var =
      drift_since_tare_var(sn.force_drift_N_per_sqrt_s, mass_window_start_s_ - tare_end_s_,
                           window_s, tare_length_s_) +
      tare_mean_var(sn.force_noise_std_N) +
      sn.force_noise_std_N * sn.force_noise_std_N * params_.safety.nominal_period_s /
          std::max(window_s, params_.safety.nominal_period_s);
  mass_std_kg_ = std::sqrt(force_var) / params_.conditioning.gravity_base_m_per_s2.norm();
  com_accumulator_.reset();
  com_filtered_primed_ = false;
  com_window_start_s_ = -1.0;
  return true;
}

// Eqs. 14-16 over the CoM window (after the compensation's ramp and com.delay_s), then the lock.
void WrenchAwareController::com_window_step(const ConditionedWrench& cw, const Vec3& force_residual,
                                            double dt) {
  const auto& cp = params_.com;
  const double ramp = params_.mass.compensation_ramp_s;
  const double open = ramp + cp.delay_s;
  if (segment_.time_s >= open && cw.f_base.norm() >= cp.min_force_N) {
    if (com_window_start_s_ < 0.0) com_window_start_s_ = time_s_;
    com_accumulator_.add(cw.f_base, cw.tau_tcp_base, cw.lever_base, force_residual,
                         cw.specific_force_base);
    if (excited_creep_check()) slip_.add_lock_sample(slip_sample(cw, force_residual, dt));
    Vec3 f = cw.f_base;
    Vec3 tau = cw.tau_tcp_base;
    if (cp.remove_force_drift) com_accumulator_.unbias(f, tau, cw.lever_base);
    com_sample_ = single_sample_com(f, tau);
    if (!com_filtered_primed_) {
      com_filtered_ = com_sample_;
      com_filtered_primed_ = true;
    }
    com_filtered_ += (dt / (cp.filter_time_constant_s + dt)) * (com_sample_ - com_filtered_);
    com_ = solve_window();
  }
  if (cp.target_std_m > 0.0) check_com_hold(com_window_time_s());
  if (segment_.time_s >= open + com_window_end_s()) {
    lock_com();
    if (phase_ == Phase::kComWindow) enter(Phase::kToMeasurement);
  }
}

// Pre-place and place: released on a support met early, else at the corrected place point.
void WrenchAwareController::place_step(const Vec3& force_residual, double dt) {
  if (released_on_support(force_residual, dt)) return;
  if (reached_reference()) {
    if (phase_ == Phase::kPrePlace) {
      if (!slip_.levelled(R_target_base_, R_actual_)) return;
      enter(Phase::kPlace);
    } else {
      begin_release();
    }
  }
}

void WrenchAwareController::release_step(const GripperState& gripper, double dt) {
  const auto& grip = params_.gripper;
  if (!gripper.moving && !gripper.object_detected) {
    segment_.fingers_settled_s += dt;
    if (segment_.fingers_settled_s >= grip.release_settle_s) {
      R_target_base_ = R_start_base_;  // no longer levelling a payload
      slip_.end_levelling();
      enter(Phase::kRetreatLift);
    }
  } else if (segment_.time_s > grip.release_timeout_s) {
    raise(fault::kReleaseFailed);
  }
}

// Back at the pick location: the next layer starts with no estimate, or the task is done.
void WrenchAwareController::retreat_step() {
  if (!reached_reference()) return;
  if (layer_ + 1 < params_.placement.layers) {
    ++layer_;
    com_locked_ = false;
    mass_ = MassEstimate{};
    mass_std_kg_ = 0.0;
    com_ = ComSolution{};
    slip_.reset();
    grip_ = GripDiagnostics{};
    grip_.force_N = params_.gripper.grip_force_N;
    enter(Phase::kApproach);
  } else {
    enter(Phase::kDone);
  }
}

// After every phase's step: a payload lost while carrying, a segment that took too long.
void WrenchAwareController::check_segment(const ConditionedWrench& cw, double dt) {
  // While carrying, a vanished payload force means the object is gone.
  if (phase_traits(phase_).loss_check && mass_.mass_kg > kMinPayloadForLossCheck_kg) {
    if (payload_force_vanished(cw.f_base)) {
      segment_.payload_lost_s += dt;
      if (segment_.payload_lost_s >= kPayloadLostDebounce_s) raise(fault::kPayloadLost);
    } else {
      segment_.payload_lost_s = 0.0;
    }
  }
  if (phase_ != Phase::kDone && phase_ != Phase::kFault &&
      segment_.time_s > params_.task.segment_timeout_s) {
    raise(fault::kSegmentTimeout);
  }
}

// One step of the task sequence: drift tracking and the slip checks the phase table asks for,
// then the phase's own step, then the checks every segment has.
void WrenchAwareController::advance_task(const ControllerInput& in, double dt) {
  const double tcp_speed = in.tcp_speed_base.head<3>().norm();
  const ConditionedWrench& cw = conditioner_.last();
  const PhaseTraits& traits = phase_traits(phase_);
  // What the force would be without contact: zero for a rigid payload in free space (m_hat = 0
  // before the grasp).
  const Vec3 force_residual = cw.f_base + mass_.mass_kg * cw.specific_force_base;
  if (traits.tracks_drift) track_free_drift(force_residual, dt);
  if (apply(slip_.update(slip_sample(cw, force_residual, dt), traits))) return;

  switch (phase_) {
    case Phase::kStartupTare:
    case Phase::kTare:
      tare_step(tcp_speed, dt);
      break;
    case Phase::kToStart:
      if (reached_reference()) enter(Phase::kApproach);
      break;
    case Phase::kApproach:
      if (reached_reference()) enter(Phase::kDescend);
      break;
    case Phase::kDescend:
      if (reached_reference()) enter(Phase::kTare);
      break;
    case Phase::kGrasp:
      grasp_step(in.gripper, dt);
      break;
    case Phase::kLiftClear:
      slip_.record_lift(cw.f_base, cw.specific_force_base, dt);
      if (reached_reference()) enter(Phase::kLoadCheck);
      break;
    case Phase::kLoadCheck:
      load_check_step(cw, force_residual, dt);
      break;
    case Phase::kMassWindow:
      mass_window_step(cw, force_residual, dt);
      break;
    case Phase::kComWindow:
      com_window_step(cw, force_residual, dt);
      break;
    case Phase::kToMeasurement:
      if (reached_reference())
        enter(excited_creep_check() && slip_.has_reference() ? Phase::kCreepWindow
                                                             : Phase::kPrePlace);
      break;
    case Phase::kPrePlace:
    case Phase::kPlace:
      place_step(force_residual, dt);
      break;
    case Phase::kCreepWindow:
      creep_window_step(cw, force_residual, dt);
      break;
    case Phase::kSetDownAbove:
      if (reached_reference()) enter(Phase::kSetDown);
      break;
    case Phase::kSetDown:
      if (reached_reference()) begin_release();
      break;
    case Phase::kRelease:
      release_step(in.gripper, dt);
      break;
    case Phase::kRetreatLift:
      // Clear of the placed object the task is done; the retreat waypoint is the way back to
      // the pick location for the next layer.
      if (reached_reference()) {
        enter(!stopping_ && layer_ + 1 < params_.placement.layers ? Phase::kRetreat : Phase::kDone);
      }
      break;
    case Phase::kRetreat:
      retreat_step();
      break;
    case Phase::kDone:
    case Phase::kFault:
      break;
  }
  check_segment(cw, dt);
}

// The first step after construction or reset(): its pose is the start, every estimate empty.
void WrenchAwareController::start(const ControllerInput& in) {
  R_target_base_ = rotation_from_rotvec(in.tcp_pose_base.tail<3>());
  R_start_base_ = R_target_base_;
  slip_.reset();
  sensor_check_.reset();
  admittance_.reset(p_tcp_);
  ideal_.reset(p_tcp_);
  excitation_offset_ = excitation_velocity_ = Vec3::Zero();
  conditioner_.reset();
  mass_estimator_.reset();
  com_accumulator_.reset();
  mass_ = MassEstimate{};
  mass_std_kg_ = 0.0;
  com_ = ComSolution{};
  mass_locked_ = com_locked_ = gripper_close_ = tare_running_ = false;
  compensation_gain_ = 0.0;
  layer_ = 0;
  time_s_ = 0.0;
  grip_ = GripDiagnostics{};
  grip_.force_N = params_.gripper.grip_force_N;
  stopping_ = false;
  p_pick_ = p_tcp_;
  p_ref_ = p_tcp_;
  com_used_.setZero();
  pre_place_cmd_ = params_.task.waypoints.pre_place_m;
  place_cmd_ = params_.task.waypoints.place_m;
  enter(Phase::kStartupTare);
  initialized_ = true;
}

StepStatus WrenchAwareController::step(const ControllerInput& in, double dt_measured,
                                       ControllerOutput& out) {
  if (!input_is_finite(in)) faults_ |= fault::kNonFiniteInput;
  const int periods = period_count(dt_measured, params_.safety);
  if (periods == 0) faults_ |= fault::kBadPeriod;
  periods_this_step_ = periods;
  if (faults_ != 0) {
    phase_ = Phase::kFault;
    out.twist_base.setZero();
    out.accel_m_per_s2 = params_.safety.speedl_accel_m_per_s2;
    fill_output(out);
    return StepStatus::kFault;
  }

  p_tcp_ = in.tcp_pose_base.head<3>();
  R_actual_ = rotation_from_rotvec(in.tcp_pose_base.tail<3>());
  if (!initialized_) start(in);
  // Every timer runs on whole periods of the fixed period, never on the measured dt.
  missed_periods_ += periods - 1;
  const double dt = periods * params_.safety.nominal_period_s;
  time_s_ += dt;
  segment_.time_s += dt;

  const ToolFrames frames = tool_frames(in.tcp_pose_base, params_.tool);
  const ConditionedWrench& cw = conditioner_.update(
      in.ft_raw_wrench, in.tool_accelerometer_m_per_s2, in.tcp_speed_base, frames, periods);

  advance_task(in, dt);

  // Eq. 9: F_exc = m_hat (a - g), ramped in after the mass lock.
  if (mass_locked_ && params_.mass.compensation) {
    const double ramp = params_.mass.compensation_ramp_s;
    compensation_gain_ = ramp > 0.0 ? std::min(1.0, compensation_gain_ + dt / ramp) : 1.0;
  }
  f_exc_ = mass_locked_ ? Vec3(compensation_gain_ * mass_.mass_kg * cw.specific_force_base)
                        : Vec3::Zero();
  // Eq. 2 in this project's convention: F_adm = F_measured + F_exc = F_measured - F_payload.
  f_adm_ = cw.f_base + f_exc_;
  if (f_adm_.norm() > params_.safety.max_external_force_N) raise(fault::kForceLimit);

  const Vec3 f_in = phase_traits(phase_).admittance_held ? Vec3::Zero() : f_adm_;
  if (admittance_.step(f_in, p_ref_, periods)) warnings_ |= warning::kSpeedLimited;
  ideal_.step(Vec3::Zero(), p_ref_, periods);

  const TaskParams& task = params_.task;
  if (admittance_.velocity().norm() < task.settle_speed_m_per_s) {
    segment_.settle_timer_s += dt;
  } else {
    segment_.settle_timer_s = 0.0;
  }
  // Sensor noise keeps the virtual speed up while the net motion stays small: settled also when
  // a window of settle_time_s moved the virtual state less than settle_speed times its length.
  segment_.settle_window_s += dt;
  if (segment_.settle_window_s >= task.settle_time_s) {
    const double moved_m = (admittance_.position() - segment_.settle_anchor).norm();
    segment_.settled_by_window = segment_.settled_by_window ||
                                 moved_m < task.settle_speed_m_per_s * segment_.settle_window_s;
    segment_.settle_anchor = admittance_.position();
    segment_.settle_window_s = 0.0;
  }

  const bool stopped = phase_ == Phase::kFault || phase_ == Phase::kDone;
  // The designed excitation moves the TCP off the admittance state by e, de/dt = v_exc - k e (the
  // tracking feedback pulls it back): disturbance-free motion, so the ideal trajectory carries it.
  excitation_offset_ +=
      (excitation_velocity_ - params_.safety.tracking_gain_per_s * excitation_offset_) * dt;
  const Vec3 v_excitation = stopped ? Vec3::Zero() : excitation_velocity();
  excitation_velocity_ = v_excitation;
  if (stopped) {
    out.twist_base.setZero();
  } else {
    const Vec3 v = admittance_.velocity() +
                   params_.safety.tracking_gain_per_s * (admittance_.position() - p_tcp_);
    const Vec3 w = params_.orientation.gain_per_s *
                   rotvec_from_rotation(R_target_base_ * R_actual_.transpose());
    out.twist_base.head<3>() = clamp_norm(v + v_excitation, params_.admittance.max_speed_m_per_s);
    out.twist_base.tail<3>() = clamp_norm(w, params_.orientation.max_angular_speed_rad_per_s);
  }
  out.accel_m_per_s2 = params_.safety.speedl_accel_m_per_s2;
  fill_output(out);
  if (phase_ == Phase::kFault) return StepStatus::kFault;
  return phase_ == Phase::kDone ? StepStatus::kDone : StepStatus::kOk;
}

void WrenchAwareController::fill_output(ControllerOutput& out) const {
  out.gripper.close = gripper_close_;
  out.gripper.force_N = grip_.force_N;
  out.gripper.speed_m_per_s = params_.gripper.finger_speed_m_per_s;
  ControllerDiagnostics& d = out.diag;
  const ConditionedWrench& cw = conditioner_.last();
  d.phase = phase_;
  d.layer = layer_;
  d.faults = faults_;
  d.warnings = warnings_;
  d.time_s = time_s_;
  d.periods_this_step = periods_this_step_;
  d.missed_periods = missed_periods_;
  d.admittance.p_ref_base = p_ref_;
  d.admittance.p_virtual_base = admittance_.position();
  d.admittance.v_virtual_base = admittance_.velocity();
  d.admittance.p_ideal_base = ideal_.position() + excitation_offset_;
  d.wrench.f_base = cw.f_base;
  d.wrench.tau_tcp_base = cw.tau_tcp_base;
  d.wrench.specific_force_base = cw.specific_force_base;
  d.wrench.f_exc_base = f_exc_;
  d.wrench.f_adm_base = f_adm_;
  d.mass.mass_kg = mass_.mass_kg;
  d.mass.spread_kg = mass_.spread_kg;
  d.mass.std_kg = mass_std_kg_;
  d.mass.samples = mass_.samples;
  d.mass.locked = mass_locked_;
  d.com.batch_m = com_.r_m;
  d.com.filtered_m = com_filtered_;
  d.com.sample_m = com_sample_;
  d.com.std_m = com_.samples > 0 ? axis_std(com_covariance(), com_) : Vec3::Zero();
  d.com.singular_values = com_.singular_values;
  d.com.condition_number = com_.condition_number;
  d.com.rank = com_.rank;
  d.com.unobservable_direction = com_.unobservable_direction;
  d.com.samples = com_.samples;
  d.com.locked = com_locked_;
  d.com.used_m = com_used_;
  d.placement.place_cmd_base = place_cmd_;
  slip_.fill(d.slip);
  slip_.fill(d.creep);
  sensor_check_.fill(d.sensor);
  d.grip = grip_;
}

}  // namespace wabench::controller
