#include "robot/rtde/ur_status.hpp"

#include <array>

namespace wabench::rtde {
namespace {

template <std::size_t N>
std::string described(const char* field, long long code, long long first,
                      const std::array<const char*, N>& names) {
  const long long i = code - first;
  const bool known = i >= 0 && i < static_cast<long long>(N);
  return std::string(field) + " " + std::to_string(code) + " (" +
         (known ? names[static_cast<std::size_t>(i)] : "unknown") + ")";
}

}  // namespace

std::string describe_safety_mode(std::int32_t code) {
  static const std::array<const char*, 13> kNames = {"normal",
                                                     "reduced",
                                                     "protective stop",
                                                     "recovery",
                                                     "safeguard stop",
                                                     "system emergency stop",
                                                     "robot emergency stop",
                                                     "violation",
                                                     "fault",
                                                     "validate joint id",
                                                     "undefined",
                                                     "automatic mode safeguard stop",
                                                     "system three position enabling stop"};
  return described("safety_mode", code, 1, kNames);
}

std::string describe_runtime_state(std::uint32_t code) {
  static const std::array<const char*, 6> kNames = {"stopping", "stopped", "playing",
                                                    "pausing",  "paused",  "resuming"};
  return described("runtime_state", code, 0, kNames);
}

std::string describe_robot_mode(std::int32_t code) {
  static const std::array<const char*, 10> kNames = {
      "no controller", "disconnected", "confirm safety", "booting", "power off",
      "power on",      "idle",         "backdrive",      "running", "updating firmware"};
  return described("robot_mode", code, -1, kNames);
}

}  // namespace wabench::rtde
