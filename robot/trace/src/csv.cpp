#include "robot/trace/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace wabench::trace {

void append_double(std::string& line, double v) {
  if (!std::isfinite(v)) return;
  char buf[32];
  // Shortest of %.15g/%.16g/%.17g that reads back exactly keeps files readable and exact.
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (precision == 17 || std::strtod(buf, nullptr) == v) break;
  }
  line += buf;
}

void append_int(std::string& line, long long v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%lld", v);
  line += buf;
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
  const std::string line = row + '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

}  // namespace wabench::trace
