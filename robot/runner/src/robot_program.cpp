#include "robot/runner/robot_program.hpp"

#include <cctype>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "robot/gripper/robotiq_protocol.hpp"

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

// Number of arguments a definition accepts: [required, required + optional].
using Arity = std::pair<int, int>;

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

// Top-level comma-separated items of `text` (no nesting of strings with commas in URScript
// parameter lists and our calls).
int count_items(const std::string& text) {
  if (text.find_first_not_of(" \t") == std::string::npos) return 0;
  int items = 1;
  int depth = 0;
  char quote = 0;
  for (const char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '(' || c == '[') {
      ++depth;
    } else if (c == ')' || c == ']') {
      --depth;
    } else if (c == ',' && depth == 0) {
      ++items;
    }
  }
  return items;
}

// `def name(params):` lines of a script, comments ignored: name -> arity.
std::map<std::string, Arity> definitions(const std::string& text) {
  std::map<std::string, Arity> defs;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t hash = line.find('#');
    const std::size_t def = line.find("def ");
    if (def == std::string::npos || (hash != std::string::npos && hash < def) ||
        line.find_first_not_of(" \t") != def)
      continue;
    std::size_t at = def + 4;
    while (at < line.size() && line[at] == ' ') ++at;
    std::size_t end = at;
    while (end < line.size() && is_name_char(line[end])) ++end;
    const std::size_t open = line.find('(', end);
    const std::size_t close = line.find(')', open);
    if (end == at || open == std::string::npos || close == std::string::npos) continue;
    const std::string params = line.substr(open + 1, close - open - 1);
    const int all = count_items(params);
    int optional = 0;
    for (const char c : params) optional += c == '=' ? 1 : 0;
    defs[line.substr(at, end - at)] = {all - optional, all};
  }
  return defs;
}

// Every call `rq_...(args)` in `code`: name and argument count.
std::vector<std::pair<std::string, int>> rq_calls(const std::string& code) {
  std::vector<std::pair<std::string, int>> calls;
  for (std::size_t at = code.find("rq_"); at != std::string::npos; at = code.find("rq_", at + 1)) {
    if (at > 0 && is_name_char(code[at - 1])) continue;
    std::size_t end = at;
    while (end < code.size() && is_name_char(code[end])) ++end;
    if (end >= code.size() || code[end] != '(') continue;
    int depth = 0;
    std::size_t close = end;
    for (; close < code.size(); ++close) {
      if (code[close] == '(') ++depth;
      if (code[close] == ')' && --depth == 0) break;
    }
    calls.emplace_back(code.substr(at, end - at),
                       count_items(code.substr(end + 1, close - end - 1)));
  }
  return calls;
}

// Throws std::invalid_argument unless `preamble` defines every rq_ function `code` calls, with
// an arity that takes the call's arguments: a URCap version whose preamble lacks one would
// otherwise only fail on the controller, after the arm started moving.
void check_urcap_calls(const std::string& preamble, const std::string& file,
                       const std::string& code) {
  const std::map<std::string, Arity> defs = definitions(preamble);
  for (const auto& [name, args] : rq_calls(code)) {
    const auto def = defs.find(name);
    if (def == defs.end())
      throw std::invalid_argument("runner.gripper.urcap_preamble_file " + file +
                                  " does not define " + name +
                                  "(), which the robot program calls: expected the Robotiq "
                                  "gripper URCap's preamble");
    if (args < def->second.first || args > def->second.second)
      throw std::invalid_argument("runner.gripper.urcap_preamble_file " + file + ": " + name +
                                  " takes " + std::to_string(def->second.first) + "-" +
                                  std::to_string(def->second.second) +
                                  " arguments, the robot program passes " + std::to_string(args));
  }
}

// URScript lines setting `out` to where `value` lies in [min, max], in percent, clamped to 0-100
// (what the URCap's rq_set_force_norm / rq_set_speed_norm take); floats throughout, so the
// clamp does not change the variable's type.
std::string percent_of_range(const std::string& out, const std::string& value, double min,
                             double max) {
  std::ostringstream s;
  s << out << " = (" << value << " - " << min << ") / " << (max - min) / 100.0 << "\n"
    << "if " << out << " < 0:\n  " << out << " = 0.0\nelif " << out << " > 100:\n  " << out
    << " = 100.0\nend\n";
  return s.str();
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
    // What this relies on, checked against public copies of the Robotiq gripper URCap's
    // preamble (each function also takes an optional last argument gripper_socket="1", the
    // socket the preamble opens to the URCap server, 127.0.0.1:63352):
    // - rq_activate_and_wait(): resets only an inactive gripper, sets ACT 1, returns at STA 3.
    //   A move before activation is refused with a fault, so it runs first, at the start pose.
    // - rq_set_force_norm(f), rq_set_speed_norm(s): 0-100 %, sent as ceil(x * 2.55) (FOR, SPE);
    //   0 % is the 2F-140's least force or speed, not zero (robotiq_protocol.hpp's ranges).
    // - rq_close() / rq_open(): request POS 255 / 0 and GTO 1; they return once PRE echoes the
    //   request, not when the fingers stop (the _and_wait variants block).
    // - rq_is_motion_complete(): True once OBJ is 1, 2 or 3. There is no rq_is_gripper_moving.
    // - rq_is_object_detected(): True for OBJ 1 or 2 (stopped on an object).
    // - rq_current_pos_norm(): floor(POS / 2.55), 0 = open .. 100 = closed (0.14 m .. 0 on a
    //   2F-140, linear).
    // URScript's and/or take and give booleans only, hence the if-blocks for the status word.
    const std::string& file = params.gripper.urcap_preamble_file;
    const std::string urcap = read_file(file);
    preamble = urcap +
               "\n# wabench: the gripper must be active before the first move\n"
               "rq_activate_and_wait()\n"
               "global gripper_moved = False";
    // Called again with the same close when the force or speed changes while closed: rq_close
    // then requests POS 255 with GTO 1 once more, with the new FOR.
    call = percent_of_range("wabench_force_norm", "gripper_force", gripper::k2F140MinForce_N,
                            gripper::k2F140MaxForce_N) +
           percent_of_range("wabench_speed_norm", "gripper_speed", gripper::k2F140MinSpeed_m_per_s,
                            gripper::k2F140MaxSpeed_m_per_s) +
           "rq_set_force_norm(wabench_force_norm)\n"
           "rq_set_speed_norm(wabench_speed_norm)\n"
           "if gripper_close:\n  rq_close()\nelse:\n  rq_open()\nend\n"
           "gripper_moved = True";
    status =
        "gripper_status = 0\n"
        "if gripper_moved and not rq_is_motion_complete():\n  gripper_status = 1\nend\n"
        "if rq_is_object_detected():\n  gripper_status = gripper_status + 2\nend\n"
        "write_output_integer_register(26, gripper_status)\n"
        "write_output_float_register(24, 0.14 * (1.0 - rq_current_pos_norm() / 100.0))";
    check_urcap_calls(urcap, file, preamble.substr(urcap.size()) + "\n" + call + "\n" + status);
  } else if (params.gripper.interface == GripperInterface::kRobotiqSocket) {
    // The runner drives the gripper over the URCap's server itself and reads its state there:
    // no gripper call here, constant status registers.
    preamble = "# gripper driven by the runner over the Robotiq URCap server (port " +
               std::to_string(params.gripper.socket_port) + ")";
    call = "# (no gripper call: robotiq_socket)";
    status = "write_output_integer_register(26, 0)\nwrite_output_float_register(24, -1.0)";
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
