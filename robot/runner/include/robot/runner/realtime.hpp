#pragma once
/// Real-time scheduling for a control loop's thread: SCHED_FIFO at a priority, as a UR's client
/// PC should run its RTDE loop (a 2 ms cycle cannot wait for a time slice on a busy machine).

#include <string>

namespace wabench::runner {

/// Puts the calling thread under SCHED_FIFO at `priority` (1-99). Returns an empty string on
/// success, else why not (e.g. no CAP_SYS_NICE / RLIMIT_RTPRIO); the thread then keeps its
/// scheduling. Priority 0 does nothing and succeeds.
std::string set_realtime_priority(int priority);

}  // namespace wabench::runner
