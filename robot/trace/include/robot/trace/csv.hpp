#pragma once
/// CSV writing shared by every result file: numbers that read back exactly, rows written whole.

#include <cstdio>
#include <string>
#include <vector>

namespace wabench::trace {

/// Appends v so that it reads back bit-identically (17 significant digits, shortest form where
/// it round-trips); NaN and inf are written as an empty field (a missing value).
void append_double(std::string& line, double v);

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

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace wabench::trace
