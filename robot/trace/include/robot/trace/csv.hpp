#pragma once
/// CSV writing shared by every result file: numbers that read back exactly, rows written whole.

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wabench::trace {

/// Appends v so that it reads back bit-identically: the shortest text that does, as std::to_chars
/// writes it (e.g. 0.1, 1e-05, 1e+05); NaN and inf are written as an empty field (a missing value).
void append_double(std::string& line, double v);
/// Characters of the longest such text (-2.2250738585072014e-308).
inline constexpr int kMaxDoubleChars = 24;
/// Room with which format_double writes in place (it copies in fixed-size blocks).
inline constexpr int kDoubleScratchChars = 48;
/// The same text written to [first, last), which has room for kMaxDoubleChars; returns its end
/// (first for NaN, inf, or too little room). With kDoubleScratchChars of room it writes there
/// directly (bytes past the returned end are clobbered), else through a copy.
char* format_double(char* first, char* last, double v);

/// Appends an integer.
void append_int(std::string& line, long long v);

/// Appends text, quoted when it holds a comma, quote or newline.
void append_text(std::string& line, const std::string& text);

/// A CSV file written row by row; each row goes out in one write and is flushed, so a run
/// killed at any moment leaves whole rows only (plus at most one torn last line, which
/// readers drop). Throws std::runtime_error naming the path on I/O errors.
class CsvFile {
 public:
  /// Creates (or truncates) path and writes the header line.
  CsvFile(const std::string& path, const std::vector<std::string>& header);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  /// Writes one row (without its newline) and flushes it.
  void write_row(const std::string& row);
  /// Writes whole rows, each ending in a newline, in one write, and flushes them.
  void write_lines(std::string_view lines);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// A CSV file read back: its header and complete rows. A last line without its newline (a
/// write torn by a kill) and rows whose field count differs from the header's are dropped and
/// counted. A line ending in CRLF is read as ending in LF. Throws std::runtime_error naming the
/// path if it cannot be read, std::invalid_argument naming it if it holds no header line.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int dropped_rows = 0;

  /// Column position of name, or throws std::runtime_error naming it.
  std::size_t column(const std::string& name) const;
  /// The column's index, or none when the header lacks it.
  std::optional<std::size_t> find_column(const std::string& name) const;
};
CsvTable read_csv(const std::string& path);

/// Splits one CSV line (RFC 4180 quoting) into fields.
std::vector<std::string> split_csv_line(const std::string& line);

/// Joins fields into one CSV line, quoting where needed.
std::string join_csv_line(const std::vector<std::string>& fields);

}  // namespace wabench::trace
