#include "robot_link.hpp"

#include <chrono>
#include <cstdint>
#include <exception>

#include "robot/rtde/fields.hpp"
#include "robot/rtde/socket.hpp"
#include "robot/runner/realtime.hpp"
#include "robot/runner/robot_program.hpp"

namespace wabench::runner {
namespace {

using std::chrono::milliseconds;

std::string version_text(const rtde::ControllerVersion& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.bugfix) +
         " build " + std::to_string(v.build);
}

// Refuses a controller whose RTDE lacks a field the runner reads.
void check_version(const rtde::ControllerVersion& v) {
  const rtde::SoftwareVersion software{v.major, v.minor};
  for (const std::string& name : output_recipe_names()) {
    const auto spec = rtde::find_output_spec(name);
    if (spec && !rtde::available_in(*spec, software))
      throw SetupFailure("controller software " + version_text(v) + " has no RTDE field " + name +
                         " (from " + std::to_string(spec->since.major) + "." +
                         std::to_string(spec->since.minor) +
                         " on): the runner needs it; update the robot's software");
  }
}

// Activates an inactive gripper (its fingers stroke once); the arm has not moved.
std::unique_ptr<gripper::RobotiqSocketGripper> open_robotiq(const RunnerParams& params,
                                                            const LogSink& log) {
  gripper::RobotiqSocketOptions o;
  o.host = params.gripper.socket_host.empty() ? params.robot_host : params.gripper.socket_host;
  o.port = static_cast<std::uint16_t>(params.gripper.socket_port);
  auto robotiq = std::make_unique<gripper::RobotiqSocketGripper>(o);
  log("Robotiq gripper at " + o.host + ":" + std::to_string(o.port) + " active");
  return robotiq;
}

void send_program(const RunnerParams& params, const std::string& program) {
  rtde::TcpSocket script = rtde::TcpSocket::connect(
      params.robot_host, static_cast<std::uint16_t>(params.script_port), milliseconds(2000));
  script.send_all(
      rtde::ByteSpan(reinterpret_cast<const std::uint8_t*>(program.data()), program.size()),
      milliseconds(2000));
}

}  // namespace

void open_robot_link(RobotLink& link, const RunnerParams& params, const RunnerOptions& options,
                     double output_rate_hz, const LogSink& log, RunResult& result) {
  bool connected = false;
  try {
    if (!options.trace_path.empty())
      link.trace = std::make_unique<trace::TraceRecorder>(
          options.trace_path, options.trace_buffer_rows, std::chrono::milliseconds(10),
          options.timings_path);
    const std::string program =
        options.program.empty() ? render_robot_program(params) : options.program;
    if (const std::string why = set_realtime_priority(options.realtime_priority); !why.empty())
      log("warning: " + why + "; the loop runs with normal scheduling");
    link.client.set_log_callback([sink = &log](const rtde::TextMessage& m) {
      (*sink)("robot [" + m.source + "]: " + m.message);
    });
    link.client.connect(params.robot_host, static_cast<std::uint16_t>(params.rtde_port));
    connected = true;
    const rtde::ControllerVersion version = link.client.controller_version();
    result.controller_version = version_text(version);
    log("controller software " + result.controller_version);
    check_version(version);
    link.outputs = link.client.setup_outputs(output_rate_hz, output_recipe_names());
    link.inputs = link.client.setup_inputs(input_recipe_names());
    link.out_fields = bind_outputs(link.outputs);
    link.in_fields = bind_inputs(link.inputs);
    if (params.gripper.interface == GripperInterface::kRobotiqSocket)
      link.robotiq = open_robotiq(params, log);
    link.client.start();
    // Only now the program: a refused START leaves the robot untouched. Packages streamed
    // meanwhile wait in the socket (a few ms; the controller drops clients after seconds).
    send_program(params, program);
  } catch (const SetupFailure&) {
    throw;
  } catch (const rtde::SocketError& e) {
    throw SetupFailure(std::string(e.what()) + (connected ? kBootRestartHint : ""));
  } catch (const std::exception& e) {
    throw SetupFailure(e.what());
  }
  log("robot program sent to " + params.robot_host + ":" + std::to_string(params.script_port));
}

void close_robot_link(RobotLink& link, RunResult& result, const LogSink& log) {
  try {
    if (link.client.is_connected()) {
      link.client.pause();
      link.client.disconnect();
    }
  } catch (const rtde::Error& e) {
    log(std::string("while disconnecting: ") + e.what());
  }
  if (link.trace) {
    link.trace->flush();
    result.trace_high_water = link.trace->high_water();
    if (link.trace->failed()) log("trace " + link.trace->path() + ": " + link.trace->error());
  }
}

}  // namespace wabench::runner
