#include "robot/trace/csv.hpp"

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace wabench::trace {

namespace {

// "00" "01" ... "99": two digits per lookup.
constexpr std::array<char, 200> kDigitPairs = [] {
  std::array<char, 200> pairs{};
  for (std::size_t i = 0; i < 100; ++i) {
    pairs[2 * i] = static_cast<char>('0' + i / 10);
    pairs[2 * i + 1] = static_cast<char>('0' + i % 10);
  }
  return pairs;
}();

constexpr std::uint64_t kPow10[] = {1,
                                    10,
                                    100,
                                    1000,
                                    10000,
                                    100000,
                                    1000000,
                                    10000000,
                                    100000000,
                                    1000000000,
                                    10000000000,
                                    100000000000,
                                    1000000000000,
                                    10000000000000,
                                    100000000000000,
                                    1000000000000000,
                                    10000000000000000,
                                    100000000000000000};

// Writes x < 10^8 as exactly eight digits.
void write_eight_digits(char* out, std::uint32_t x) {
  const std::uint32_t hi = x / 10000, lo = x % 10000;
  std::memcpy(out, &kDigitPairs[2 * (hi / 100)], 2);
  std::memcpy(out + 2, &kDigitPairs[2 * (hi % 100)], 2);
  std::memcpy(out + 4, &kDigitPairs[2 * (lo / 100)], 2);
  std::memcpy(out + 6, &kDigitPairs[2 * (lo % 100)], 2);
}

// Decimal digits of a significand below 10^17 (a double's shortest one): the digits of x are
// written as seventeen, zero-padded, at out; returns how many are significant (the last ones).
int write_significand(char* out, std::uint64_t x) {
  out[0] = static_cast<char>('0' + x / 10000000000000000);
  const std::uint64_t rest = x % 10000000000000000;
  write_eight_digits(out + 1, static_cast<std::uint32_t>(rest / 100000000));
  write_eight_digits(out + 9, static_cast<std::uint32_t>(rest % 100000000));
  // floor(log10(x)) from the bit length, corrected by one comparison.
  const int guess = ((64 - __builtin_clzll(x)) * 1233) >> 12;
  return guess + (x >= kPow10[guess] ? 1 : 0);
}

// The layout of format_double at out, which has room for kDoubleScratchChars (the copies are of
// fixed size and run past the text's end).
char* write_double(char* out, double v) {
  if (std::signbit(v)) *out++ = '-';
  if (v == 0.0) {
    *out++ = '0';
    return out;
  }
  const auto decimal = fmt::detail::dragonbox::to_decimal(std::fabs(v));
  char padded[40];  // 17 digits, and room for the 17-byte copies that start among them
  const int n = write_significand(padded, decimal.significand);
  const char* digits = padded + 17 - n;
  const int e = decimal.exponent;  // |v| = digits x 10^e
  const int sci_exponent = e + n - 1;
  const int sci_length = n + (n > 1 ? 1 : 0) + 2 + (std::abs(sci_exponent) >= 100 ? 3 : 2);
  const int fixed_length = e >= 0 ? n + e : (n + e > 0 ? n + 1 : 2 - e);
  if (fixed_length <= sci_length) {
    if (e > 0 && std::fabs(v) >= 0x1p53) {
      // std::to_chars writes an integer of 2^53 and above with all its exact digits (the
      // shortest ones and zeros read back the same); such values are rare in a trace.
      return std::to_chars(out, out + kMaxDoubleChars, std::fabs(v)).ptr;
    }
    if (e >= 0) {  // digits and up to five zeros
      std::memcpy(out, digits, 17);
      std::memset(out + n, '0', 8);
      return out + n + e;
    }
    if (n + e > 0) {  // the point among the digits
      const int before = n + e;
      std::memcpy(out, digits, 17);
      out[before] = '.';
      std::memcpy(out + before + 1, digits + before, 17);
      return out + n + 1;
    }
    // 0.000ddd: at most three zeros after the point
    std::memcpy(out, "0.000", 5);
    std::memcpy(out + 2 - (n + e), digits, 17);
    return out + 2 - e;
  }
  out[0] = digits[0];
  out[1] = '.';
  std::memcpy(out + 2, digits + 1, 16);
  out += n > 1 ? n + 1 : 1;
  *out++ = 'e';
  *out++ = sci_exponent < 0 ? '-' : '+';
  const auto magnitude = static_cast<unsigned>(std::abs(sci_exponent));
  if (magnitude >= 100) *out++ = static_cast<char>('0' + magnitude / 100);
  std::memcpy(out, &kDigitPairs[2 * (magnitude % 100)], 2);
  return out + 2;
}

}  // namespace

char* format_double(char* first, char* last, double v) {
  // The shortest text that reads back exactly, laid out as std::to_chars(first, last, v) lays it
  // out (fixed or scientific, whichever is shorter; fixed on a tie): files stay readable and
  // exact. The digits come from fmt's Dragonbox and are laid out by fixed-size copies.
  if (!std::isfinite(v) || last - first < kMaxDoubleChars) return first;
  if (last - first >= kDoubleScratchChars) return write_double(first, v);
  char text[kDoubleScratchChars];
  const char* end = write_double(text, v);
  std::memcpy(first, text, kMaxDoubleChars);
  return first + (end - text);
}

void append_double(std::string& line, double v) {
  char buf[kDoubleScratchChars];  // room to be written in place
  line.append(buf, format_double(buf, buf + sizeof buf, v));
}

void append_int(std::string& line, long long v) {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, ec == std::errc() ? end : buf);
}

void append_text(std::string& line, const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) {
    line += text;
    return;
  }
  line += '"';
  for (const char c : text) {
    if (c == '"') line += '"';
    line += c;
  }
  line += '"';
}

CsvFile::CsvFile(const std::string& path, const std::vector<std::string>& header) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i > 0) line += ',';
    append_text(line, header[i]);
  }
  write_row(line);
}

CsvFile::~CsvFile() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvFile::write_row(const std::string& row) {
  write_lines(row + '\n');
}

void CsvFile::write_lines(std::string_view lines) {
  if (std::fwrite(lines.data(), 1, lines.size(), file_) != lines.size() || std::fflush(file_) != 0)
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::string join_csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    append_text(line, fields[i]);
  }
  return line;
}

std::optional<std::size_t> CsvTable::find_column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

std::size_t CsvTable::column(const std::string& name) const {
  if (const auto i = find_column(name)) return *i;
  throw std::runtime_error("no column " + name);
}

namespace {

// read_csv's parse of the file's text; `where` names it in errors.
CsvTable parse_csv(std::string_view text, const std::string& where) {
  CsvTable table;
  std::size_t start = 0;
  bool first = true;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {  // torn last line
      ++table.dropped_rows;
      break;
    }
    std::size_t stop = end;
    if (stop > start && text[stop - 1] == '\r') --stop;  // CRLF
    const std::string line(text.substr(start, stop - start));
    start = end + 1;
    if (first) {
      table.header = split_csv_line(line);
      first = false;
      continue;
    }
    auto fields = split_csv_line(line);
    if (fields.size() != table.header.size()) {
      ++table.dropped_rows;
      continue;
    }
    table.rows.push_back(std::move(fields));
  }
  if (first)
    throw std::invalid_argument(where + " has no header line: expected a CSV file with a header");
  return table;
}

}  // namespace

CsvTable read_csv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  std::string text;
  char buf[65536];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw std::runtime_error("cannot read " + path + " (a folder, or a read error)");
  return parse_csv(text, path);
}

}  // namespace wabench::trace
