#pragma once
/// The robot side of the runner's register protocol (robot/urscript/wabench_speedl.script and
/// robot/runner/include/robot/runner/register_map.hpp), executed by the virtual UR5e.
///
/// - ScriptAssembler cuts a secondary-interface byte stream into programs: a `def name(): ...
///   end` block, which the controller runs once its end has arrived (UR's layout: the def in
///   column 1 first, nothing after the end; a call after it is a program of its own, refused).
/// - parse_wabench_program() recognises the runner's program and reads the values the runner
///   filled in (watchdog rate and action, stale-cycle limit, stopl deceleration); anything else
///   is refused with a reason, as a controller refuses a script that does not compile.
/// - RegisterProgram executes the script's main loop once per 2 ms cycle against a RobotBackend,
///   statement for statement, including that stopl() blocks until the tool is at rest (the loop
///   and the counter echo pause meanwhile) and that the watchdog sees updates, not values.
///
/// URScript ignores indentation, so block structure is found from the keywords (def, thread, if,
/// while, for open; elif, else continue; end closes).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "harness/virtual_robot/robot_backend.hpp"
#include "harness/virtual_robot/rtde_fields.hpp"

namespace wabench::harness {

/// What rtde_set_watchdog does when its input is not updated in time.
enum class WatchdogAction : std::uint8_t {
  kIgnore,  ///< "ignore": nothing
  kPause,   ///< "pause": the program pauses (the arm stops)
  kStop,    ///< "stop": the program stops (the arm stops)
};

/// The values the runner filled into the script's placeholders.
struct WabenchProgram {
  std::string watchdog_input;    ///< rtde_set_watchdog variable, e.g. "input_int_register_24"
  InputField watchdog_field;     ///< its register
  double watchdog_min_hz = 0.0;  ///< required update rate [Hz]
  WatchdogAction watchdog_action = WatchdogAction::kStop;  ///< on a missed update
  int stale_cycles = 0;              ///< stop when the counter stayed equal this many cycles
  double stop_decel_m_per_s2 = 0.0;  ///< stopl deceleration [m/s^2]
  /// The gripper status lines report the gripper (Robotiq URCap); false when they write
  /// constants (tool digital output: 0 and the constant width, -1 = unknown).
  bool gripper_feedback = true;
  double constant_width_m = -1.0;  ///< width written without feedback [m]
  /// The gripper thread drives the gripper from the register protocol (a URCap rq_close/rq_open
  /// or set_tool_digital_out call); false when the program has no gripper call (robotiq_socket:
  /// the runner drives the gripper over the URCap's server).
  bool gripper_commanded = true;
  /// The main loop calls the gripper again when the force or speed register changes while
  /// closed (the script compares `force_cmd != gripper_force`); false for a script that calls
  /// it on a change of the close register only.
  bool gripper_regrip = true;
};

/// Outcome of parse_wabench_program: a program, or the reason it was refused.
struct ProgramParse {
  std::optional<WabenchProgram> program;  ///< set when recognised
  std::string error;                      ///< why not, when refused
};

/// Recognises the runner's wabench_speedl program in `text` (see the file comment).
ProgramParse parse_wabench_program(std::string_view text);

/// Cuts a script stream into complete programs. Not thread-safe; allocates (not for the cycle).
class ScriptAssembler {
 public:
  /// Appends received text.
  void feed(std::string_view chunk);
  /// Pops the next complete program, or nullopt if none is complete: a top-level def through
  /// its closing end (with what came before it), or a statement outside any def on its own.
  std::optional<std::string> next_program();
  /// The connection closed: returns (and clears) whatever text is left, possibly empty.
  std::string take_rest();

 private:
  std::string buffer_;
  std::size_t scanned_ = 0;  // complete lines of buffer_ already classified
  int depth_ = 0;            // block depth after the scanned lines
  std::string def_name_;     // name of the top-level def being read
};

/// Thresholds under which stopl() considers the tool at rest.
struct RestThresholds {
  double linear_m_per_s = 1e-4;     ///< |v| below this [m/s]
  double angular_rad_per_s = 1e-3;  ///< and |w| below this [rad/s]
};

/// What a cycle of the program did, for the server's status fields.
enum class ProgramEvent : std::uint8_t {
  kRunning,          ///< still running
  kEnded,            ///< mode 2: stopped and ended (output_int_register_25 = 3)
  kWatchdogStopped,  ///< the watchdog stopped the program
  kWatchdogPaused,   ///< the watchdog paused the program
};

/// The script's main loop, one call per controller cycle. Allocation-free, never throws.
class RegisterProgram {
 public:
  /// A program about to execute its first statement.
  explicit RegisterProgram(const WabenchProgram& program, RestThresholds rest = {});

  /// One cycle: reads `in`, writes the output registers into `out`, commands `backend`.
  /// `previous` is the backend's snapshot at the end of the last cycle.
  ProgramEvent step(const InputRegisters& in, const RobotSnapshot& previous, RobotBackend& backend,
                    RegisterBank& out);

  /// The program's parameters.
  const WabenchProgram& program() const { return program_; }
  /// True while a stopl() is waiting for the tool to come to rest.
  bool in_stopl() const { return stopping_; }

 private:
  // One pass of the while-loop body up to its blocking motion call.
  ProgramEvent iterate(const InputRegisters& in, RobotBackend& backend, RegisterBank& out);
  std::uint32_t watchdog_updates(const InputRegisters& in) const;

  WabenchProgram program_;
  RestThresholds rest_;
  bool started_ = false;
  std::int32_t last_counter_ = 0;
  int stale_ = 0;
  bool gripper_close_ = false;
  double gripper_force_N_ = 0.0;  // the script's globals gripper_force and gripper_speed
  double gripper_speed_m_per_s_ = 0.0;
  bool stopping_ = false;        // inside stopl()
  bool end_after_stop_ = false;  // the stopl() after the loop (mode 2)
  std::uint32_t watchdog_seen_ = 0;
  long long watchdog_quiet_cycles_ = 0;
  long long watchdog_limit_cycles_ = 0;
};

}  // namespace wabench::harness
