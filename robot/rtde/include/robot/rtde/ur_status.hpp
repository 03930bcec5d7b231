#pragma once
// Status codes a UR controller reports over RTDE (robot_mode, safety_mode, runtime_state), as the
// RTDE guide numbers them: one definition for the runner, its safety checks and the virtual UR5e.

#include <cstdint>
#include <string>

namespace wabench::rtde {

/// robot_mode (INT32).
enum class RobotMode : std::int32_t {
  kNoController = -1,
  kDisconnected = 0,
  kConfirmSafety = 1,
  kBooting = 2,
  kPowerOff = 3,
  kPowerOn = 4,
  kIdle = 5,
  kBackdrive = 6,
  kRunning = 7,
  kUpdatingFirmware = 8,
};

/// safety_mode (INT32).
enum class SafetyMode : std::int32_t {
  kNormal = 1,
  kReduced = 2,
  kProtectiveStop = 3,
  kRecovery = 4,
  kSafeguardStop = 5,
  kSystemEmergencyStop = 6,
  kRobotEmergencyStop = 7,
  kViolation = 8,
  kFault = 9,
  kValidateJointId = 10,
  kUndefinedSafetyMode = 11,
  kAutomaticModeSafeguardStop = 12,
  kSystemThreePositionEnablingStop = 13,
};

/// runtime_state (UINT32): the state of the program running on the controller.
enum class RuntimeState : std::uint32_t {
  kStopping = 0,
  kStopped = 1,
  kPlaying = 2,
  kPausing = 3,
  kPaused = 4,
  kResuming = 5,
};

/// "safety_mode 3 (protective stop)"; unknown codes say so. Allocates (logs only).
std::string describe_safety_mode(std::int32_t code);
/// "runtime_state 4 (paused)".
std::string describe_runtime_state(std::uint32_t code);
/// "robot_mode 7 (running)".
std::string describe_robot_mode(std::int32_t code);

constexpr std::int32_t code(RobotMode m) {
  return static_cast<std::int32_t>(m);
}
constexpr std::int32_t code(SafetyMode m) {
  return static_cast<std::int32_t>(m);
}
constexpr std::uint32_t code(RuntimeState s) {
  return static_cast<std::uint32_t>(s);
}

}  // namespace wabench::rtde
