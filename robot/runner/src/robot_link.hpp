#pragma once
/// The runner's first and last stage: opening everything that talks to the robot (trace file,
/// RTDE connection, controller version, recipes, gripper, robot program) and closing it again.
/// Private to the runner library; Ur5eRunner::run() is the only caller.

#include <functional>
#include <memory>
#include <string>

#include "robot/gripper/robotiq_socket_gripper.hpp"
#include "robot/rtde/client.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/runner/runner.hpp"
#include "robot/runner/runner_params.hpp"
#include "robot/trace/trace_recorder.hpp"

namespace wabench::runner {

/// Where the runner's log lines go (Ur5eRunner::set_log).
using LogSink = std::function<void(const std::string&)>;

/// Appended to a connection error seen soon after connecting: the likely cause.
inline constexpr const char* kBootRestartHint =
    "; a controller that booted less than about a minute ago restarts its RTDE server once: wait "
    "until it has booted fully, then start again";

/// Everything the runner holds open towards the robot while it runs. The members are made in
/// this order and destroyed in reverse: the gripper before the RTDE connection, the trace last.
struct RobotLink {
  std::unique_ptr<trace::TraceRecorder> trace;  ///< null without RunnerOptions::trace_path
  rtde::RtdeClient client;
  rtde::Recipe outputs;  ///< the output recipe the controller answered
  rtde::Recipe inputs;   ///< the input recipe the controller answered
  OutputFields out_fields;
  InputFields in_fields;
  std::unique_ptr<gripper::RobotiqSocketGripper> robotiq;  ///< null unless kRobotiqSocket
};

/// Setup: opens the trace, sets the calling thread's real-time priority, connects, checks the
/// controller version (into result.controller_version), sets up and binds both recipes,
/// activates a Robotiq socket gripper, sends START and only then uploads the robot program.
/// Every failure is a SetupFailure naming its cause, thrown before anything is commanded.
/// `log` must outlive the link (the client's text messages go to it).
void open_robot_link(RobotLink& link, const RunnerParams& params, const RunnerOptions& options,
                     double output_rate_hz, const LogSink& log, RunResult& result);

/// Shutdown's last step, after the program was told to end: pauses and closes the connection
/// (errors logged, not thrown), then waits for the trace to be written and reports its high
/// water mark in result.trace_high_water.
void close_robot_link(RobotLink& link, RunResult& result, const LogSink& log);

}  // namespace wabench::runner
