#include "robot/runner/safety.hpp"

#include <algorithm>

#include "robot/rtde/ur_status.hpp"

namespace wabench::runner {

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kSafetyMode:
      return "safety_mode";
    case StopReason::kMissedDeadline:
      return "missed_deadline";
    case StopReason::kControllerFault:
      return "controller_fault";
    case StopReason::kWorkspace:
      return "workspace";
    case StopReason::kForceLimit:
      return "force_limit";
    case StopReason::kSignal:
      return "signal";
    case StopReason::kDone:
      return "done";
    case StopReason::kDisconnected:
      return "disconnected";
    case StopReason::kProgramStopped:
      return "program_stopped";
    case StopReason::kInternalError:
      return "internal_error";
    case StopReason::kTrace:
      return "trace";
    case StopReason::kGripper:
      return "gripper";
  }
  return "unknown";
}

StopReason SafetySupervisor::check_input(const controller::ControllerInput& in, int safety_mode) {
  const double f = in.ft_raw_wrench.head<3>().norm();
  force_over_in_a_row_ = f <= limits_.max_force_N ? 0 : force_over_in_a_row_ + 1;
  if (safety_mode != rtde::code(rtde::SafetyMode::kNormal)) return StopReason::kSafetyMode;
  const Eigen::Vector3d p = in.tcp_pose_base.head<3>();
  if (!p.allFinite() || (p.array() < limits_.workspace_min_m.array()).any() ||
      (p.array() > limits_.workspace_max_m.array()).any())
    return StopReason::kWorkspace;
  // NaN counts as over the limit: !(f <= max).
  if (force_over_in_a_row_ >= limits_.force_limit_samples) return StopReason::kForceLimit;
  return StopReason::kNone;
}

StopReason SafetySupervisor::package_arrived(long gap_cycles) {
  missed_in_a_row_ = static_cast<int>(std::clamp(gap_cycles - 1, 0L, 1L << 30));
  return missed_in_a_row_ > limits_.max_missed_packages ? StopReason::kMissedDeadline
                                                        : StopReason::kNone;
}

StopReason SafetySupervisor::package_overdue() {
  ++missed_in_a_row_;
  return missed_in_a_row_ > limits_.max_missed_packages ? StopReason::kMissedDeadline
                                                        : StopReason::kNone;
}

void SafetySupervisor::clamp(controller::ControllerOutput& out) const {
  if (!out.twist_base.allFinite()) out.twist_base.setZero();
  out.twist_base.head<3>() =
      controller::clamp_norm(out.twist_base.head<3>(), limits_.max_speed_m_per_s);
  out.twist_base.tail<3>() =
      controller::clamp_norm(out.twist_base.tail<3>(), limits_.max_angular_speed_rad_per_s);
  if (!(out.accel_m_per_s2 > 0.0)) out.accel_m_per_s2 = limits_.stop_decel_m_per_s2;
  out.accel_m_per_s2 = std::min(out.accel_m_per_s2, limits_.max_accel_m_per_s2);
}

}  // namespace wabench::runner
