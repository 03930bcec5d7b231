#pragma once
/// The register protocol between ur5e_rtde_runner and its robot-side URScript program
/// (robot/urscript/wabench_speedl.script), and the virtual UR5e that executes the same protocol.
/// Registers 24 and up are the ones meant for external RTDE clients (0-23 may belong to
/// fieldbus adapters).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wabench::runner {

/// Commands in input_int_register_25.
enum class RobotMode : std::int32_t {
  kStop = 0,    ///< stopl: decelerate and hold
  kSpeedl = 1,  ///< speedl(twist, accel, steptime) every cycle
  kExit = 2,    ///< stop and end the program
};

/// States the program reports in output_int_register_25.
enum class ProgramState : std::int32_t {
  kNotRunning = 0,
  kMoving = 1,   ///< executing speedl
  kStopped = 2,  ///< stopped: on request or a stale counter
  kEnded = 3,
};

/// Input registers (client -> robot).
inline constexpr int kCounterRegister = 24;       ///< input_int: sequence counter, +1 per cycle
inline constexpr int kModeRegister = 25;          ///< input_int: RobotMode
inline constexpr int kGripperCloseRegister = 26;  ///< input_int: 1 close, 0 open
inline constexpr int kTwistRegister0 = 24;        ///< input_double 24-29: vx vy vz wx wy wz
inline constexpr int kAccelRegister = 30;         ///< input_double: speedl acceleration
inline constexpr int kGripForceRegister = 31;     ///< input_double: grip force [N]
inline constexpr int kFingerSpeedRegister = 32;   ///< input_double: finger speed [m/s]
/// Output registers (robot -> client).
inline constexpr int kEchoRegister = 24;           ///< output_int: last counter seen
inline constexpr int kProgramStateRegister = 25;   ///< output_int: ProgramState
inline constexpr int kGripperStatusRegister = 26;  ///< output_int: bit 0 moving, bit 1 object
inline constexpr int kGripperWidthRegister = 24;   ///< output_double: finger opening [m]

/// Names of the input recipe, in the order the runner fills them.
std::vector<std::string> input_recipe_names();

/// Names of the output recipe: what the controller needs, the robot's status, the echo.
std::vector<std::string> output_recipe_names();

}  // namespace wabench::runner
