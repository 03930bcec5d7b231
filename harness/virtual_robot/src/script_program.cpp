#include "harness/virtual_robot/script_program.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <vector>

#include "robot/runner/register_map.hpp"

namespace wabench::harness {
namespace {

constexpr std::string_view kProgramName = "wabench_speedl";

enum class LineKind : std::uint8_t { kBlank, kOpen, kContinue, kEnd, kStatement };

struct Line {
  LineKind kind = LineKind::kBlank;
  std::string_view code;  // comment and surrounding blanks removed
};

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// Drops a '#' comment that is not inside a string literal.
std::string_view strip_comment(std::string_view s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return s.substr(0, i);
    }
  }
  return s;
}

std::string_view first_word(std::string_view code) {
  std::size_t n = 0;
  while (n < code.size() &&
         (std::isalnum(static_cast<unsigned char>(code[n])) != 0 || code[n] == '_')) {
    ++n;
  }
  return code.substr(0, n);
}

Line classify(std::string_view raw) {
  Line line;
  line.code = trim(strip_comment(raw));
  if (line.code.empty()) {
    return line;
  }
  const std::string_view word = first_word(line.code);
  const bool colon = line.code.back() == ':';
  if (word == "end" && line.code.size() == 3) {
    line.kind = LineKind::kEnd;
  } else if (colon && (word == "def" || word == "thread" || word == "if" || word == "while" ||
                       word == "for")) {
    line.kind = LineKind::kOpen;
  } else if (colon && (word == "elif" || word == "else")) {
    line.kind = LineKind::kContinue;
  } else {
    line.kind = LineKind::kStatement;
  }
  return line;
}

// Name of `def name():`, empty for any other line.
std::string_view def_name(const Line& line) {
  if (line.kind != LineKind::kOpen || first_word(line.code) != "def") {
    return {};
  }
  std::string_view rest = trim(line.code.substr(3));
  const std::string_view name = first_word(rest);
  rest = trim(rest.substr(name.size()));
  return rest == "():" ? name : std::string_view{};
}

std::optional<double> parse_number(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

// The text with comments removed, so commented-out calls are not read as the program's.
std::string code_only(std::string_view text) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    out.append(strip_comment(text.substr(pos, eol - pos)));
    out.push_back('\n');
    pos = eol + 1;
  }
  return out;
}

// The layout UR's interface takes from a client: the first line `def <name>():` in column 1, the
// last `end` closing it, nothing outside (a comment before the def, or a call after the end -
// "NameError" on the controller - is refused). Blank lines are allowed anywhere.
std::string checked_top_level(std::string_view text) {
  int depth = 0;
  int line_no = 0;
  bool seen_def = false;
  bool def_done = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view raw = text.substr(pos, eol - pos);
    const Line line = classify(raw);
    pos = eol + 1;
    ++line_no;
    const bool empty = raw.find_first_not_of(" \t\r") == std::string_view::npos;
    if (empty) continue;
    const std::string where = " (line " + std::to_string(line_no) + ")";
    if (depth == 0) {
      if (def_done) {
        return "'" + std::string(trim(raw)) + "' after the " + std::string(kProgramName) +
               " block's end: a program sent to the robot ends with its 'end'" + where;
      }
      if (line.kind == LineKind::kBlank) {
        return "a comment before 'def " + std::string(kProgramName) +
               "():': a program sent to the robot starts with its def in column 1" + where;
      }
      const std::string_view name = def_name(line);
      if (name.empty()) {
        return "not a program: top-level statement '" + std::string(line.code) +
               "' before any def" + where;
      }
      if (name != kProgramName) {
        return "not the wabench program: found 'def " + std::string(name) + "()'" + where;
      }
      if (raw.front() != 'd') {
        return "'def " + std::string(kProgramName) + "():' indented: expected it in column 1" +
               where;
      }
      seen_def = true;
    }
    if (line.kind == LineKind::kOpen) {
      ++depth;
    } else if (line.kind == LineKind::kEnd) {
      if (--depth < 0) {
        return "'end' without an open block" + where;
      }
      def_done = depth == 0;
    } else if (line.kind == LineKind::kContinue && depth == 0) {
      return "'" + std::string(line.code) + "' outside an if block" + where;
    }
  }
  if (!seen_def) {
    return "no 'def " + std::string(kProgramName) + "():' block";
  }
  if (depth != 0) {
    return "syntax error: " + std::to_string(depth) + " block(s) not closed with 'end'";
  }
  return {};
}

}  // namespace

ProgramParse parse_wabench_program(std::string_view text) {
  ProgramParse out;
  if (const std::size_t open = text.find("{{"); open != std::string_view::npos) {
    const std::size_t close = text.find("}}", open);
    out.error =
        "unfilled placeholder " +
        std::string(text.substr(
            open, close == std::string_view::npos ? std::string_view::npos : close + 2 - open));
    return out;
  }
  out.error = checked_top_level(text);
  if (!out.error.empty()) {
    return out;
  }

  const std::string s = code_only(text);
  WabenchProgram p;
  std::smatch m;
  static const std::regex kWatchdog(
      R"re(rtde_set_watchdog\(\s*"([^"]*)"\s*,\s*([^,)]+?)\s*,\s*"([^"]*)"\s*\))re");
  if (!std::regex_search(s, m, kWatchdog)) {
    out.error =
        "no rtde_set_watchdog(\"input\", hz, \"action\") call: a dead client would leave "
        "the arm moving";
    return out;
  }
  p.watchdog_input = m[1].str();
  const std::optional<InputField> field = find_input_field(p.watchdog_input);
  if (!field || (field->target != InputTarget::kIntRegister &&
                 field->target != InputTarget::kDoubleRegister)) {
    out.error =
        "rtde_set_watchdog: '" + p.watchdog_input + "' is not an input int or double register";
    return out;
  }
  p.watchdog_field = *field;
  const std::optional<double> hz = parse_number(m[2].str());
  if (!hz || *hz <= 0.0) {
    out.error = "rtde_set_watchdog: min frequency '" + m[2].str() + "' is not a positive number";
    return out;
  }
  p.watchdog_min_hz = *hz;
  const std::string action = m[3].str();
  if (action == "stop") {
    p.watchdog_action = WatchdogAction::kStop;
  } else if (action == "pause") {
    p.watchdog_action = WatchdogAction::kPause;
  } else if (action == "ignore") {
    p.watchdog_action = WatchdogAction::kIgnore;
  } else {
    out.error = "rtde_set_watchdog: action '" + action + "' is not ignore, pause or stop";
    return out;
  }

  static const std::regex kStale(R"re(stale_cycles\s*<\s*([^\s:]+))re");
  if (!std::regex_search(s, m, kStale)) {
    out.error = "no 'stale_cycles < N' test in the speedl branch";
    return out;
  }
  const std::optional<double> stale = parse_number(m[1].str());
  if (!stale || *stale < 1.0 || *stale > 1e6 || std::floor(*stale) != *stale) {
    out.error = "stale-cycle limit '" + m[1].str() + "' is not a positive integer";
    return out;
  }
  p.stale_cycles = static_cast<int>(*stale);

  static const std::regex kStopl(R"re(stopl\(\s*([^)]+?)\s*\))re");
  if (!std::regex_search(s, m, kStopl)) {
    out.error = "no stopl(decel) call";
    return out;
  }
  const std::optional<double> decel = parse_number(m[1].str());
  if (!decel || *decel <= 0.0) {
    out.error = "stopl deceleration '" + m[1].str() + "' is not a positive number";
    return out;
  }
  p.stop_decel_m_per_s2 = *decel;

  static const std::regex kConstantStatus(
      R"re(write_output_integer_register\(\s*26\s*,\s*0\s*\))re");
  static const std::regex kConstantWidth(
      R"re(write_output_float_register\(\s*24\s*,\s*([-+0-9.eE]+)\s*\))re");
  p.gripper_feedback = !std::regex_search(s, kConstantStatus);
  if (!p.gripper_feedback && std::regex_search(s, m, kConstantWidth)) {
    p.constant_width_m = parse_number(m[1].str()).value_or(-1.0);
  }
  static const std::regex kGripperCall(R"re(\b(rq_close|rq_open|set_tool_digital_out)\s*\()re");
  p.gripper_commanded = std::regex_search(s, kGripperCall);
  static const std::regex kRegrip(R"re(\bforce_cmd\s*!=\s*gripper_force\b)re");
  p.gripper_regrip = std::regex_search(s, kRegrip);
  out.program = std::move(p);
  out.error.clear();
  return out;
}

void ScriptAssembler::feed(std::string_view chunk) {
  buffer_.append(chunk);
}

std::optional<std::string> ScriptAssembler::next_program() {
  while (true) {
    const std::size_t eol = buffer_.find('\n', scanned_);
    if (eol == std::string::npos) {
      return std::nullopt;
    }
    const Line line = classify(std::string_view(buffer_).substr(scanned_, eol - scanned_));
    scanned_ = eol + 1;
    if (line.kind == LineKind::kBlank) {
      continue;
    }
    // A statement outside any def is a program of its own, as the controller takes it (a call
    // after a def's end among them), and the parse refuses it.
    const bool whole = (depth_ == 0 && line.kind != LineKind::kOpen) ||
                       (line.kind == LineKind::kEnd && depth_ == 1 && !def_name_.empty());
    if (depth_ == 0 && line.kind == LineKind::kOpen) {
      def_name_ = std::string(def_name(line));
    }
    if (line.kind == LineKind::kOpen) {
      ++depth_;
    } else if (line.kind == LineKind::kEnd && depth_ > 0) {
      --depth_;
    }
    if (whole) {
      std::string program = buffer_.substr(0, scanned_);
      buffer_.erase(0, scanned_);
      scanned_ = 0;
      depth_ = 0;
      def_name_.clear();
      return program;
    }
  }
}

std::string ScriptAssembler::take_rest() {
  std::string rest = std::move(buffer_);
  buffer_.clear();
  scanned_ = 0;
  depth_ = 0;
  def_name_.clear();
  return rest;
}

RegisterProgram::RegisterProgram(const WabenchProgram& program, RestThresholds rest)
    : program_(program), rest_(rest) {
  // Fires once the input has been quiet for longer than 1 / min_hz.
  // (The epsilon keeps 50 Hz at exactly 10 cycles despite rounding.)
  watchdog_limit_cycles_ =
      static_cast<long long>(std::floor(1.0 / (program_.watchdog_min_hz * kCyclePeriod_s) + 1e-9));
}

std::uint32_t RegisterProgram::watchdog_updates(const InputRegisters& in) const {
  const auto i = static_cast<std::size_t>(program_.watchdog_field.index);
  return program_.watchdog_field.target == InputTarget::kIntRegister ? in.int_updates[i]
                                                                     : in.double_updates[i];
}

ProgramEvent RegisterProgram::step(const InputRegisters& in, const RobotSnapshot& previous,
                                   RobotBackend& backend, RegisterBank& out) {
  using runner::kCounterRegister;
  using runner::kProgramStateRegister;
  if (!started_) {
    // Statements before the loop: the watchdog is armed, last_counter read, state 1 written.
    started_ = true;
    watchdog_seen_ = watchdog_updates(in);
    last_counter_ = in.values.int_registers[kCounterRegister];
    out.int_registers[kProgramStateRegister] =
        static_cast<std::int32_t>(runner::ProgramState::kMoving);
  }

  if (program_.watchdog_action != WatchdogAction::kIgnore) {
    const std::uint32_t updates = watchdog_updates(in);
    if (updates != watchdog_seen_) {
      watchdog_seen_ = updates;
      watchdog_quiet_cycles_ = 0;
    } else if (++watchdog_quiet_cycles_ > watchdog_limit_cycles_) {
      backend.command_stop(program_.stop_decel_m_per_s2);
      return program_.watchdog_action == WatchdogAction::kStop ? ProgramEvent::kWatchdogStopped
                                                               : ProgramEvent::kWatchdogPaused;
    }
  }

  // The gripper thread reports every cycle, whatever the main loop is doing.
  if (program_.gripper_feedback) {
    out.int_registers[runner::kGripperStatusRegister] =
        (previous.gripper_moving ? 1 : 0) | (previous.gripper_object_detected ? 2 : 0);
    out.double_registers[runner::kGripperWidthRegister] = previous.gripper_width_m;
  } else {
    out.int_registers[runner::kGripperStatusRegister] = 0;
    out.double_registers[runner::kGripperWidthRegister] = program_.constant_width_m;
  }

  if (stopping_) {
    const bool at_rest = previous.actual_tcp_speed_base.head<3>().norm() < rest_.linear_m_per_s &&
                         previous.actual_tcp_speed_base.tail<3>().norm() < rest_.angular_rad_per_s;
    if (!at_rest) {
      backend.command_stop(program_.stop_decel_m_per_s2);
      return ProgramEvent::kRunning;
    }
    stopping_ = false;
    if (end_after_stop_) {
      // stopl(); kill gripper; write_output_integer_register(25, 3)
      out.int_registers[kProgramStateRegister] =
          static_cast<std::int32_t>(runner::ProgramState::kEnded);
      return ProgramEvent::kEnded;
    }
    out.int_registers[kProgramStateRegister] =
        static_cast<std::int32_t>(runner::ProgramState::kStopped);
  }
  return iterate(in, backend, out);
}

ProgramEvent RegisterProgram::iterate(const InputRegisters& in, RobotBackend& backend,
                                      RegisterBank& out) {
  const auto& ints = in.values.int_registers;
  const auto& doubles = in.values.double_registers;
  const std::int32_t counter = ints[runner::kCounterRegister];
  const std::int32_t mode = ints[runner::kModeRegister];
  stale_ = counter == last_counter_ ? stale_ + 1 : 0;
  last_counter_ = counter;
  out.int_registers[runner::kEchoRegister] = counter;

  const bool close_cmd = ints[runner::kGripperCloseRegister] == 1;
  const double force_cmd = doubles[runner::kGripForceRegister];
  const double speed_cmd = doubles[runner::kFingerSpeedRegister];
  const bool regrip = program_.gripper_regrip && close_cmd &&
                      (force_cmd != gripper_force_N_ || speed_cmd != gripper_speed_m_per_s_);
  if (close_cmd != gripper_close_ || regrip) {
    gripper_close_ = close_cmd;
    gripper_force_N_ = force_cmd;
    gripper_speed_m_per_s_ = speed_cmd;
    if (program_.gripper_commanded) backend.command_gripper(close_cmd, force_cmd, speed_cmd);
  }

  if (mode == static_cast<std::int32_t>(runner::RobotMode::kExit)) {
    stopping_ = true;
    end_after_stop_ = true;
    backend.command_stop(program_.stop_decel_m_per_s2);
  } else if (mode == static_cast<std::int32_t>(runner::RobotMode::kSpeedl) &&
             stale_ < program_.stale_cycles) {
    Vec6 twist;
    for (int i = 0; i < 6; ++i) {
      twist[i] = doubles[static_cast<std::size_t>(runner::kTwistRegister0 + i)];
    }
    backend.command_speedl(twist, doubles[runner::kAccelRegister]);
    out.int_registers[runner::kProgramStateRegister] =
        static_cast<std::int32_t>(runner::ProgramState::kMoving);
  } else {
    // Stop on request or a stale counter; register 25 becomes 2 once stopl() returns.
    stopping_ = true;
    backend.command_stop(program_.stop_decel_m_per_s2);
  }
  return ProgramEvent::kRunning;
}

}  // namespace wabench::harness
