#include "robot/gripper/robotiq_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace wabench::gripper {
namespace {

constexpr std::array<std::string_view, kRobotiqVarCount> kNames{
    "ACT", "GTO", "ATR", "ARD", "POS", "SPE", "FOR", "PRE", "OBJ", "STA", "FLT"};

constexpr int kMaxValue = 255;
constexpr std::size_t kMaxDigits = 6;  // a value reply is rejected before it could overflow

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

bool is_line_end(char c) {
  return c == '\r' || c == '\n';
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// Splits off the next blank-separated word of `rest`.
std::string_view next_word(std::string_view& rest) {
  std::size_t begin = 0;
  while (begin < rest.size() && is_blank(rest[begin])) ++begin;
  std::size_t end = begin;
  while (end < rest.size() && !is_blank(rest[end])) ++end;
  const std::string_view word = rest.substr(begin, end - begin);
  rest.remove_prefix(end);
  return word;
}

// A decimal integer of at most kMaxDigits digits, or nullopt.
std::optional<int> parse_int(std::string_view text) {
  if (text.empty() || text.size() > kMaxDigits) return std::nullopt;
  int value = 0;
  for (const char c : text) {
    if (!is_digit(c)) return std::nullopt;
    value = value * 10 + (c - '0');
  }
  return value;
}

}  // namespace

std::string_view var_name(RobotiqVar var) {
  return kNames[static_cast<std::size_t>(var)];
}

std::optional<RobotiqVar> parse_var(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<RobotiqVar>(i);
  }
  if (name == "ADR") return RobotiqVar::kArd;
  return std::nullopt;
}

bool is_writable(RobotiqVar var) {
  switch (var) {
    case RobotiqVar::kAct:
    case RobotiqVar::kGto:
    case RobotiqVar::kAtr:
    case RobotiqVar::kArd:
    case RobotiqVar::kPos:
    case RobotiqVar::kSpe:
    case RobotiqVar::kFor:
      return true;
    case RobotiqVar::kPre:
    case RobotiqVar::kObj:
    case RobotiqVar::kSta:
    case RobotiqVar::kFlt:
      return false;
  }
  return false;
}

RobotiqRequest parse_request(std::string_view line) {
  RobotiqRequest request;
  while (!line.empty() && (is_line_end(line.back()) || is_blank(line.back()))) {
    line.remove_suffix(1);
  }
  std::string_view rest = line;
  const std::string_view command = next_word(rest);
  if (command == "GET") {
    const std::optional<RobotiqVar> var = parse_var(next_word(rest));
    if (!var || !next_word(rest).empty()) return request;
    request.kind = RobotiqRequest::Kind::kGet;
    request.get = *var;
    return request;
  }
  if (command != "SET") return request;
  while (true) {
    const std::string_view name = next_word(rest);
    if (name.empty()) break;
    const std::optional<RobotiqVar> var = parse_var(name);
    const std::optional<int> value = parse_int(next_word(rest));
    if (!var || !is_writable(*var) || !value || *value > kMaxValue ||
        request.set_count == kMaxSetPairs) {
      request.set_count = 0;
      return request;
    }
    request.sets[request.set_count++] = SetPair{*var, *value};
  }
  if (request.set_count > 0) request.kind = RobotiqRequest::Kind::kSet;
  return request;
}

RobotiqReply parse_reply(std::string_view buffer, bool end_of_data) {
  RobotiqReply reply;
  std::size_t skipped = 0;
  while (skipped < buffer.size() && is_line_end(buffer[skipped])) ++skipped;
  const std::string_view text = buffer.substr(skipped);
  if (text.empty()) return reply;  // kIncomplete

  // "ack", possibly followed by its line end.
  const std::size_t ack_prefix = std::min(text.size(), kAckText.size());
  if (text.substr(0, ack_prefix) == kAckText.substr(0, ack_prefix)) {
    if (ack_prefix < kAckText.size()) {
      reply.kind = end_of_data ? RobotiqReply::Kind::kInvalid : RobotiqReply::Kind::kIncomplete;
      return reply;
    }
    std::size_t n = kAckText.size();
    if (n < text.size() && text[n] == '\r') ++n;
    if (n < text.size() && text[n] == '\n') ++n;
    reply.kind = RobotiqReply::Kind::kAck;
    reply.length = skipped + n;
    return reply;
  }

  // "<VAR> <int>\n"
  const std::size_t eol = text.find('\n');
  const bool terminated = eol != std::string_view::npos;
  if (!terminated && !end_of_data) {
    // Still a valid prefix? Three capitals, one blank, digits.
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      const bool ok = i < 3 ? (c >= 'A' && c <= 'Z') : i == 3 ? c == ' ' : is_digit(c) || c == '\r';
      if (!ok || i >= 4 + kMaxDigits + 1) {
        reply.kind = RobotiqReply::Kind::kInvalid;
        return reply;
      }
    }
    return reply;  // kIncomplete
  }
  std::string_view line = text.substr(0, terminated ? eol : text.size());
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::string_view rest = line;
  const std::optional<RobotiqVar> var = parse_var(next_word(rest));
  const std::optional<int> value = parse_int(next_word(rest));
  if (!var || !value || !next_word(rest).empty()) {
    reply.kind = RobotiqReply::Kind::kInvalid;
    return reply;
  }
  reply.kind = RobotiqReply::Kind::kValue;
  reply.var = *var;
  reply.value = *value;
  reply.length = skipped + (terminated ? eol + 1 : text.size());
  return reply;
}

int register_from_value(double value, RegisterScale scale) noexcept {
  const double reg = 255.0 * (value - scale.at_0) / (scale.at_255 - scale.at_0);
  if (!(reg > 0.0)) return 0;  // NaN too
  return reg >= 255.0 ? 255 : static_cast<int>(std::lround(reg));
}

double value_from_register(int reg, RegisterScale scale) noexcept {
  return scale.at_0 + (scale.at_255 - scale.at_0) * std::clamp(reg, 0, 255) / 255.0;
}

std::string format_set(const SetPair* pairs, std::size_t count) {
  std::string line = "SET";
  for (std::size_t i = 0; i < count; ++i) {
    line += ' ';
    line += var_name(pairs[i].var);
    line += ' ';
    line += std::to_string(pairs[i].value);
  }
  line += '\n';
  return line;
}

std::string format_get(RobotiqVar var) {
  std::string line = "GET ";
  line += var_name(var);
  line += '\n';
  return line;
}

std::string format_value(RobotiqVar var, int value) {
  std::string line(var_name(var));
  line += ' ';
  line += std::to_string(value);
  line += '\n';
  return line;
}

}  // namespace wabench::gripper
