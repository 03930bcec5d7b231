#pragma once
/// The robot-side URScript program: the shipped template filled from the runner's parameters.

#include <string>

#include "robot/runner/runner_params.hpp"

namespace wabench::runner {

/// Reads the template (params.script_file, or the shipped robot/urscript/wabench_speedl.script)
/// and fills its placeholders; throws std::runtime_error naming a missing file, and
/// std::invalid_argument if a placeholder stays unfilled or (robotiq_urcap) the URCap preamble
/// file does not define an rq_ function the program calls with a parameter list that takes the
/// call's arguments.
std::string render_robot_program(const RunnerParams& params);

/// The first line of the program, by which the virtual UR5e recognises it.
inline constexpr const char* kProgramSignature = "def wabench_speedl():";

}  // namespace wabench::runner
