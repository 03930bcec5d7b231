#include "robot/runner/robot_program.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace wabench::runner {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read robot program file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void replace_all(std::string& text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos;
       at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
}

// Indents every line after the first by `indent` so a snippet fits its place in the program.
std::string indented(const std::string& snippet, const std::string& indent) {
  std::string out;
  for (const char c : snippet) {
    out += c;
    if (c == '\n') out += indent;
  }
  return out;
}

}  // namespace

std::string render_robot_program(const RunnerParams& params) {
  std::string text = read_file(params.script_file.empty()
                                   ? std::string(WABENCH_URSCRIPT_DIR) + "/wabench_speedl.script"
                                   : params.script_file);
  std::string preamble;
  std::string call;
  std::string status;
  if (params.gripper.interface == GripperInterface::kRobotiqUrcap) {
    preamble = read_file(params.gripper.urcap_preamble_file);
    call =
        "rq_set_force_norm(gripper_force / 1.25)\n"    // 125 N = 100 %
        "rq_set_speed_norm(gripper_speed / 0.0025)\n"  // 0.25 m/s = 100 %
        "if gripper_close:\n  rq_close()\nelse:\n  rq_open()\nend";
    status =
        "write_output_integer_register(26, "
        "(rq_is_gripper_moving() and 1 or 0) + (rq_is_object_detected() and 2 or 0))\n"
        "write_output_float_register(24, 0.14 * (1.0 - rq_current_pos_norm() / 100.0))";
  } else {
    const std::string out = std::to_string(params.gripper.tool_output);
    preamble = "# gripper on tool digital output " + out;
    call = "set_tool_digital_out(" + out + ", gripper_close)";
    // No feedback: the runner infers the state from the command and the assumed travel time.
    status = "write_output_integer_register(26, 0)\nwrite_output_float_register(24, -1.0)";
  }
  replace_all(text, "{{GRIPPER_PREAMBLE}}", indented(preamble, "  "));
  replace_all(text, "{{GRIPPER_CALL}}", indented(call, "        "));
  replace_all(text, "{{GRIPPER_STATUS}}", indented(status, "      "));
  replace_all(text, "{{WATCHDOG_HZ}}", std::to_string(params.watchdog_hz));
  replace_all(text, "{{STALE_CYCLES}}", std::to_string(params.stale_cycles));
  std::ostringstream decel;
  decel << params.safety.stop_decel_m_per_s2;
  replace_all(text, "{{STOP_DECEL}}", decel.str());
  const auto left = text.find("{{");
  if (left != std::string::npos)
    throw std::invalid_argument("robot program keeps an unfilled placeholder: " +
                                text.substr(left, text.find("}}", left) + 2 - left));
  return text;
}

}  // namespace wabench::runner
