#pragma once
/// Reads a trace back into what wrote it, row by row: the controller input of each row exactly
/// (numbers are written so that they read back bit for bit), the commands and the diagnostics
/// the trace holds, the simulation's truth and the robot status where the row has them. The
/// inverse of trace_schema.hpp for `wabench metrics`, `replay` and `twin`. One row is held at a
/// time, so memory does not grow with the trace.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace wabench::trace {

/// The oldest trace schema a TraceReader reads: the columns added since are left as constructed.
inline constexpr int kOldestReadableSchema = 4;

/// Timestamp gaps of a trace: rows more than 1.5 periods after the one before (a robot trace
/// has them where packages were missed: data, not errors, up to kMaxTraceGap_s).
struct TraceGaps {
  long count = 0;
  double largest_s = 0.0;
  long largest_line = 0;  ///< file line of the row after the largest gap
  double period_s = 0.0;  ///< the median step of the first 1000 timestamps
};
/// "trace: no timestamp gaps" or "trace: 3 timestamp gaps (missed packages), the largest 0.006 s
/// before line 812".
std::string trace_gaps_text(const TraceGaps& gaps);
/// A gap longer than this is no continuous recording: the trace is refused [s].
inline constexpr double kMaxTraceGap_s = 1.0;

class TraceReader {
 public:
  /// Where a row starts, to read on from it again (the twin compares one phase at a time).
  struct Position {
    std::uint64_t offset = 0;  ///< byte offset of the row's line
    long line = 2;             ///< its file line
    std::size_t row = 0;       ///< its row index, 0 for the first
  };

  /// Opens the trace at path and checks its header: one line of unique names holding every
  /// column of the oldest readable schema. Throws std::invalid_argument naming the path (and
  /// std::runtime_error if it cannot be read).
  explicit TraceReader(const std::string& path);
  /// A trace in memory (text outlives the reader); `where` names it in errors.
  TraceReader(std::string_view text, const std::string& where);
  ~TraceReader();
  TraceReader(const TraceReader&) = delete;
  TraceReader& operator=(const TraceReader&) = delete;

  /// Reads the next row and checks it: whole (a torn last line ends the trace), each column's
  /// cells as its TraceColumn rule says (a finite number in full, whole numbers in range, empty
  /// only where the source may leave it out, a phase name), the timestamp above the one before
  /// with no gap above kMaxTraceGap_s. False after the last row; throws std::invalid_argument
  /// naming the file, line, column and what was expected (and for a trace without rows).
  bool next();
  /// Reads every row to the end (checking each); the number of rows.
  std::size_t read_to_end();
  /// The current row's position; seek() to it makes next() read that row again.
  Position position() const { return current_; }
  void seek(const Position& at);

  /// Index of the current row (0 for the first).
  std::size_t row() const { return current_.row; }
  /// Rows read so far: after the end, the trace's rows.
  std::size_t rows() const { return rows_read_; }
  /// The timestamp gaps found; complete once the end has been read.
  const TraceGaps& gaps() const { return gaps_; }

  /// The current row's controller input, bit for bit as the controller received it.
  controller::ControllerInput input() const;
  /// Its command and the diagnostics the trace holds (the rest at their defaults), every
  /// diagnostics column read back through its schema entry.
  controller::ControllerOutput output() const;
  /// Its simulation truth; none where the row has none (hardware).
  std::optional<TraceTruth> truth() const;
  /// Its robot status; none where the row has none (simulation).
  std::optional<RobotStatus> robot() const;
  /// The value of a column in the current row (NaN where empty).
  double number(std::size_t column) const;
  double number(const std::string& column) const { return number(column_index(column)); }
  /// The raw fields of the current row.
  const std::vector<std::string>& fields() const { return fields_; }

  const std::vector<std::string>& header() const { return header_; }
  /// The column's index, or none when the header lacks it.
  std::optional<std::size_t> find_column(const std::string& name) const;
  /// The column's index; throws std::invalid_argument naming the trace and the column.
  std::size_t column_index(const std::string& name) const;
  /// The file the trace came from, as the errors name it.
  const std::string& where() const { return where_; }

 private:
  bool read_line(std::string& line);
  void check_header();
  void check_cell(std::size_t c, const TraceColumn& rule);
  void check_time();
  void count_gap(double dt, long line);
  void settle_period();
  std::string at(std::size_t c) const;  // "where line L, column C"
  double num(std::size_t c) const;
  long long integer(std::size_t c) const;
  std::size_t col(const std::string& name) const { return column_index(name); }

  std::string where_;
  // The source: a file read in blocks, or text in memory.
  std::FILE* file_ = nullptr;
  std::string_view text_;
  std::string buffer_;
  std::size_t buffer_pos_ = 0;
  std::uint64_t buffer_offset_ = 0;  // file offset of buffer_[0]
  bool eof_ = false;

  std::vector<std::string> header_;
  std::unordered_map<std::string, std::size_t> index_;
  // The diagnostics columns (their lists in controller/diagnostics.hpp): position in the row.
  std::vector<std::pair<std::size_t, const TraceColumn*>> diag_columns_;
  std::optional<std::size_t> phase_column_;  // the phase's name
  std::vector<const TraceColumn*> rules_;    // per column; null for an unknown one
  std::size_t time_column_ = 0;

  // The current row: its fields, the numbers of its numeric columns (NaN where empty).
  std::vector<std::string> fields_;
  std::vector<double> values_;
  std::string line_;
  Position current_;
  Position next_;
  std::size_t rows_read_ = 0;
  bool at_end_ = false;

  // Time: the row before, and the first steps (the period is their median) until it is known.
  double last_time_ = 0.0;
  std::string last_time_text_;
  bool counting_gaps_ = true;
  bool period_known_ = false;
  std::vector<std::pair<double, long>> early_steps_;  // (step, line of the row after it)
  TraceGaps gaps_;
};

/// A number as the trace writes it: empty is NaN; anything else must be a finite decimal
/// number in full (no hex, inf, nan or overflow; throws std::invalid_argument naming `where` and
/// the text).
double parse_trace_number(const std::string& text, const std::string& where);

}  // namespace wabench::trace
