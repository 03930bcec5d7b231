#pragma once
/// Numbers in error messages: the shortest text that reads back to the same double ("0.04", not
/// "0.040000000000000001"). Allocates; for messages only.

#include <charconv>
#include <string>

namespace wabench::controller {

inline std::string number_text(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

}  // namespace wabench::controller
