#include "robot/runner/realtime.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace wabench::runner {

std::string set_realtime_priority(int priority) {
  if (priority == 0) return {};
  if (priority < 1 || priority > 99)
    return "real-time priority " + std::to_string(priority) + " is not in 1-99";
  sched_param param{};
  param.sched_priority = priority;
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param);
  if (rc != 0)
    return "SCHED_FIFO priority " + std::to_string(priority) + " refused: " + std::strerror(rc);
  return {};
}

}  // namespace wabench::runner
