#pragma once
/// Numbers as text, one place for every form the project prints. Each form is named by what it
/// writes, what it shows for NaN and inf included. Allocates; for messages, tables and result rows,
/// never the control loop.
///
/// - number_text(v): the shortest text that reads back to the same double ("0.04", not
///   "0.040000000000000001"), as std::to_chars writes it; "nan", "inf", "-inf" likewise.
/// - number_text_or_empty(v): the same for a finite v, "" for NaN and inf: the CSV form of a
///   result file (byte for byte what trace::append_double writes).
/// - number_text_significant(v, n): printf's "%.<n>g" (0.45 x 0.04 = 0.018000000000000002
///   gives "0.018" at 6).
/// - number_text_fixed(v, n): printf's "%.<n>f".
/// - table_number_text(v): a cell of a printed table (wabench's summaries, the twin's rows): 4
///   significant digits, "-" for NaN and inf.
/// The printf forms write at most 31 characters (a longer text is cut there).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace wabench::controller {

inline std::string number_text(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

inline std::string number_text_or_empty(double v) {
  return std::isfinite(v) ? number_text(v) : std::string();
}

inline std::string number_text_significant(double v, int significant_digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
  return buf;
}

inline std::string number_text_fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

inline std::string table_number_text(double v) {
  return std::isfinite(v) ? number_text_significant(v, 4) : std::string("-");
}

}  // namespace wabench::controller
