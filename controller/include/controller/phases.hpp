#pragma once
/// The task's phases and what each means, in one table that the controller and the metrics read.

#include <array>
#include <string_view>

namespace wabench::controller {

/// Task phases, in the order a trial passes them.
enum class Phase : int {
  kStartupTare = 0,  ///< still at start-up: first tare
  kToStart,          ///< to waypoint start
  kApproach,         ///< to waypoint approach
  kDescend,          ///< to waypoint grasp
  kTare,             ///< still, fingers open: tare right before the grasp
  kGrasp,            ///< fingers closing, then settling
  kLiftClear,        ///< gripper.grip_rule measured_load: lifted just clear of the support
  kLoadCheck,        ///< held there: the load and mass (eq. 8) measured, the grip force set
  kMassWindow,       ///< lifting towards measurement; mass window (eq. 8) (grip_rule fixed)
  kComWindow,        ///< compensation ramps in (eq. 9); CoM window (eqs. 14-16)
  kToMeasurement,    ///< rest of the way to waypoint measurement
  kCreepWindow,      ///< slip.creep_check excited: above the pre-place point, held under the
                     ///< excitation: r_z's change since the CoM lock measured
  kPrePlace,         ///< to the corrected pre-place point (eqs. 17-18)
  kPlace,            ///< to the corrected place point
  kSetDownAbove,     ///< grip insufficient: back above the pick point ...
  kSetDown,          ///< ... and down to it, to let go where the payload was picked
  kRelease,          ///< fingers opening, then settling
  kRetreatLift,      ///< straight up from the release point; the last layer ends here
  kRetreat,          ///< to waypoint retreat, when another layer follows
  kDone,
  kFault,
};
constexpr int kPhaseCount = static_cast<int>(Phase::kFault) + 1;

/// Where a phase's reference p_ref comes from when it begins.
enum class Reference {
  kKeep,               ///< the previous phase's reference
  kHere,               ///< the TCP where the phase begins (admittance reset there)
  kStart,              ///< waypoint start
  kApproach,           ///< waypoint approach
  kGrasp,              ///< waypoint grasp
  kMeasurement,        ///< waypoint measurement
  kCorrectedPrePlace,  ///< the pre-place point corrected by eqs. 17-18
  kCorrectedPlace,     ///< the place point corrected by eqs. 17-18
  kAbovePrePlace,      ///< the corrected pre-place point raised by slip.check_height_m
  kAboveRelease,       ///< the corrected place point raised by task.retreat_lift_m
  kRetreat,            ///< waypoint retreat
  kLiftClear,          ///< the pick point raised by gripper.lift_clear_m
  kAbovePick,          ///< the pick point at the height of waypoint approach
  kPick,               ///< where the payload was picked (the TCP when the grasp settled)
};

/// How a phase ends on its reference.
enum class Reach {
  kNone,  ///< it ends on something else (time, fingers, a window)
  kVia,   ///< within task.via_tolerance_m, or settled
  kFine,  ///< within task.fine_tolerance_m, or settled
};

/// What a phase means.
struct PhaseTraits {
  Phase phase;
  const char* name;     ///< as written in traces
  Reference reference;  ///< set when the phase begins
  Reach reach;          ///< tolerance that ends it on its reference
  /// The admittance gets no force input: still for a tare, or fingers moving (their transients
  /// are not interaction forces).
  bool admittance_held;
  /// The payload is in the grasp and carried: from the mass window to the place point.
  bool carrying;
  /// Carrying after the estimation windows, towards the place point (the transport).
  bool transport;
  /// A vanished payload force is a payload_lost fault (the mass is known, and no support can
  /// take the payload's weight yet).
  bool loss_check;
  /// In free space before a contact: the force residual f + m_hat s is averaged as drift ...
  bool tracks_drift;
  /// ... and removed from the force when the contact phase after it begins.
  bool removes_tracked_drift;
  /// Carrying in free space after the mass lock, before any support can be near: f + m_hat s
  /// leaving its drift is gross slip (slip.gross_residual_share).
  bool gross_slip_check;
  /// Its first slip.creep_window_s measures r_z in the horizontal accelerations (creep).
  bool creep_check;
};

// clang-format off
inline constexpr std::array<PhaseTraits, kPhaseCount> kPhaseTable = {{
  //  phase                  name              reference                     reach          held   carry  transp loss   track  remove  gross  creep
  {Phase::kStartupTare,   "startup_tare",   Reference::kKeep,              Reach::kNone, true,  false, false, false, false, false, false, false},
  {Phase::kToStart,       "to_start",       Reference::kStart,             Reach::kVia,  false, false, false, false, false, false, false, false},
  {Phase::kApproach,      "approach",       Reference::kApproach,          Reach::kVia,  false, false, false, false, true,  false, false, false},
  {Phase::kDescend,       "descend",        Reference::kGrasp,             Reach::kFine, false, false, false, false, false, true, false, false},
  {Phase::kTare,          "tare",           Reference::kHere,              Reach::kNone, true,  false, false, false, false, false, false, false},
  {Phase::kGrasp,         "grasp",          Reference::kKeep,              Reach::kNone, true,  false, false, false, false, false, false, false},
  {Phase::kLiftClear,     "lift_clear",     Reference::kLiftClear,         Reach::kVia,  true,  true,  false, false, false, false, false, false},
  {Phase::kLoadCheck,     "load_check",     Reference::kKeep,              Reach::kNone, true,  true,  false, false, false, false, false, false},
  {Phase::kMassWindow,    "mass_window",    Reference::kMeasurement,       Reach::kNone, false, true,  false, false, false, false, false, false},
  {Phase::kComWindow,     "com_window",     Reference::kMeasurement,       Reach::kNone, false, true,  false, true,  false, false, true,  false},
  {Phase::kToMeasurement, "to_measurement", Reference::kKeep,              Reach::kVia,  false, true,  true,  true,  false, false, true,  false},
  {Phase::kCreepWindow,   "creep_window",   Reference::kAbovePrePlace,     Reach::kNone, false, true,  true,  true,  false, false, false, false},
  {Phase::kPrePlace,      "pre_place",      Reference::kCorrectedPrePlace, Reach::kVia,  false, true,  true,  true,  true,  false, false, true},
  {Phase::kPlace,         "place",          Reference::kCorrectedPlace,    Reach::kFine, false, true,  true,  false, false, true, false, false},
  {Phase::kSetDownAbove,  "set_down_above", Reference::kAbovePick,         Reach::kVia,  true,  true,  false, false, false, false, false, false},
  {Phase::kSetDown,       "set_down",       Reference::kPick,              Reach::kFine, true,  true,  false, false, false, false, false, false},
  {Phase::kRelease,       "release",        Reference::kHere,              Reach::kNone, true,  false, false, false, false, false, false, false},
  {Phase::kRetreatLift,   "retreat_lift",   Reference::kAboveRelease,      Reach::kVia,  false, false, false, false, false, false, false, false},
  {Phase::kRetreat,       "retreat",        Reference::kRetreat,           Reach::kVia,  false, false, false, false, false, false, false, false},
  {Phase::kDone,          "done",           Reference::kKeep,              Reach::kNone, false, false, false, false, false, false, false, false},
  {Phase::kFault,         "fault",          Reference::kKeep,              Reach::kNone, false, false, false, false, false, false, false, false},
}};
// clang-format on

/// The traits of a phase (kFault's for a value outside the enum).
constexpr const PhaseTraits& phase_traits(Phase phase) {
  const int i = static_cast<int>(phase);
  return kPhaseTable[static_cast<std::size_t>(i >= 0 && i < kPhaseCount ? i : kPhaseCount - 1)];
}

/// Name of a phase ("mass_window", ...), as written in traces; "unknown" outside the enum.
constexpr const char* phase_name(Phase phase) {
  const int i = static_cast<int>(phase);
  return i >= 0 && i < kPhaseCount ? kPhaseTable[static_cast<std::size_t>(i)].name : "unknown";
}

/// The phase named `name` into `phase` (as phase_name() writes it); false for another name.
inline bool phase_from_name(std::string_view name, Phase& phase) {
  for (const PhaseTraits& t : kPhaseTable) {
    if (name == t.name) {
      phase = t.phase;
      return true;
    }
  }
  return false;
}

// The table lists the phases in enum order.
constexpr bool table_in_enum_order() {
  for (int i = 0; i < kPhaseCount; ++i)
    if (static_cast<int>(kPhaseTable[static_cast<std::size_t>(i)].phase) != i) return false;
  return true;
}
static_assert(table_in_enum_order(), "kPhaseTable must list the phases in enum order");

}  // namespace wabench::controller
