#pragma once
/// Faults injected into a VirtualUr5eServer at given robot times, counted from the moment the
/// robot program started (so "while moving" is reproducible whenever the client connects):
/// `wabench serve --fault SPEC`.
///
/// Spec forms (T in seconds of robot time after the program started, >= 0):
///   protective_stop@T     protective stop (held until the server ends)
///   drop:N@T              every client loses the next N output packages
///   delay:MS[:N]@T        the next N (default 1) output packages leave MS milliseconds late
///   disconnect@T          every RTDE connection is closed

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "harness/virtual_robot/virtual_ur5e_server.hpp"

namespace wabench::harness {

enum class FaultKind { kProtectiveStop, kDropPackages, kDelayPackages, kDisconnect };

/// One fault of a schedule.
struct ScheduledFault {
  FaultKind kind = FaultKind::kProtectiveStop;
  double after_program_start_s = 0.0;  ///< robot time after the program started [s]
  int count = 1;                       ///< packages dropped or delayed
  std::chrono::milliseconds delay{0};  ///< delay of delayed packages
  std::string spec;                    ///< the text it was parsed from
};

/// Parses one spec (see the file comment); throws std::invalid_argument quoting the spec and
/// saying what was expected.
ScheduledFault parse_fault(const std::string& spec);

/// Fires scheduled faults from the server's per-cycle observer.
class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<ScheduledFault> faults);

  /// Call from VirtualUr5eOptions::on_cycle: fires on `server` every fault that is due and
  /// reports each to `log`.
  void on_cycle(const CycleRecord& record, VirtualUr5eServer& server,
                const std::function<void(const std::string&)>& log);
  /// Every fault has fired.
  bool all_fired() const { return fired_ == faults_.size(); }
  /// Robot time at which the program started, or a negative value before [s].
  double program_start_s() const { return program_start_s_; }

 private:
  std::vector<ScheduledFault> faults_;  // sorted by time
  std::size_t fired_ = 0;
  double program_start_s_ = -1.0;
};

}  // namespace wabench::harness
