#pragma once
// The runner's robot-side program with its placeholders filled in, as the runner would send it.

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace wabench::harness::test {

/// Replaces every occurrence of `from` in `text` by `to`.
inline std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t pos = text.find(from); pos != std::string::npos;
       pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

/// robot/urscript/wabench_speedl.script as shipped, placeholders and all.
inline std::string raw_wabench_script() {
  const std::string path = std::string(WABENCH_URSCRIPT_DIR) + "/wabench_speedl.script";
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot open " + path);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The script filled in: watchdog `watchdog_hz`, `stale_cycles`, stopl(`stop_decel`). The
/// default stale limit (100 ms) is loose so scheduling jitter on a loaded machine does not stop
/// the arm in tests about something else.
inline std::string wabench_script(const std::string& watchdog_hz = "10",
                                  const std::string& stale_cycles = "50",
                                  const std::string& stop_decel = "2.0") {
  std::string s = raw_wabench_script();
  s = replace_all(s, "{{GRIPPER_PREAMBLE}}", "set_tool_voltage(24)");
  // Single-line: the template's header comment names this placeholder too.
  s = replace_all(s, "{{GRIPPER_CALL}}", "set_tool_digital_out(0, gripper_close)");
  s = replace_all(s, "{{GRIPPER_STATUS}}",
                  "write_output_integer_register(26, (rq_is_gripper_moving() and 1 or 0))\n"
                  "      write_output_float_register(24, rq_width())");
  s = replace_all(s, "{{WATCHDOG_HZ}}", watchdog_hz);
  s = replace_all(s, "{{STALE_CYCLES}}", stale_cycles);
  s = replace_all(s, "{{STOP_DECEL}}", stop_decel);
  return s;
}

}  // namespace wabench::harness::test
