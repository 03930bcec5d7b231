#pragma once
/// What the runner sends the gripper, from the controller's GripperCommand of each cycle and
/// what the interface can do:
/// - a change of `close` is a move (close or open) with the cycle's force and speed;
/// - a new force or speed while closed (the controller raising its grip force on a held object)
///   is the close again with them, a regrip, for the interfaces that can set a force (Robotiq
///   URCap and Robotiq socket: the same POS with the new FOR and GTO 1);
/// - a tool digital output cannot set a force: a regrip is skipped (kRegripSkipped once per new
///   force or speed), sent() keeps the force of the last move, skipped_regrips() counts them.
/// A new force while open is sent with the next move. sent() is what the input registers carry.
///
/// Real-time safe: no allocation, never throws.

#include "controller/controller.hpp"
#include "robot/runner/runner_params.hpp"

namespace wabench::runner {

/// What update() decided.
enum class GripperChange {
  kNone,           ///< nothing new
  kMove,           ///< close or open: send sent()
  kRegrip,         ///< still closed, new force or speed: send sent() (the close again)
  kRegripSkipped,  ///< the same on an interface that cannot set a force: nothing sent
};

/// True for the interfaces that can change the grip force of a closed gripper.
constexpr bool can_set_grip_force(GripperInterface interface) {
  return interface != GripperInterface::kToolDigitalOutput;
}

/// The filter; see the file comment.
class GripperRequests {
 public:
  /// `can_set_force`: can_set_grip_force() of the interface.
  explicit GripperRequests(bool can_set_force) : can_set_force_(can_set_force) {}

  /// The controller's command of this cycle.
  GripperChange update(const controller::GripperCommand& wanted) {
    if (wanted.close != sent_.close) {
      sent_ = wanted;
      skipped_ = wanted;
      return GripperChange::kMove;
    }
    if (!sent_.close || same_grip(wanted, sent_)) return GripperChange::kNone;
    if (can_set_force_) {
      sent_ = wanted;
      return GripperChange::kRegrip;
    }
    if (same_grip(wanted, skipped_)) return GripperChange::kNone;
    skipped_ = wanted;
    ++skipped_regrips_;
    return GripperChange::kRegripSkipped;
  }

  /// The command last sent (open, force 0 and speed 0 before the first move).
  const controller::GripperCommand& sent() const { return sent_; }
  /// Regrips skipped: each new force or speed asked for while closed on a tool digital output.
  long skipped_regrips() const { return skipped_regrips_; }

 private:
  static bool same_grip(const controller::GripperCommand& a, const controller::GripperCommand& b) {
    return a.force_N == b.force_N && a.speed_m_per_s == b.speed_m_per_s;
  }

  bool can_set_force_;
  controller::GripperCommand sent_;
  controller::GripperCommand skipped_;  // the last skipped request
  long skipped_regrips_ = 0;
};

}  // namespace wabench::runner
