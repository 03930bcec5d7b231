#pragma once
/// Reads a trace back into what wrote it: the controller input of each row exactly (numbers are
/// written so that they read back bit for bit), the commands and the diagnostics the trace
/// holds, the simulation's truth and the robot status where the row has them. The inverse of
/// trace_schema.hpp for `wabench metrics`, `replay` and `twin`.

#include <optional>
#include <string>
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
  double period_s = 0.0;  ///< the median step of the timestamps
};
/// "trace: no timestamp gaps" or "trace: 3 timestamp gaps (missed packages), the largest 0.006 s
/// before line 812".
std::string trace_gaps_text(const TraceGaps& gaps);
/// A gap longer than this is no continuous recording: the trace is refused [s].
inline constexpr double kMaxTraceGap_s = 1.0;

class TraceReader {
 public:
  /// Binds the columns of table (a trace of this schema) and checks every cell: one header
  /// with unique names, every row whole (a torn last line is dropped), each column's cells as
  /// its TraceColumn rule says (a finite number in full, whole numbers in range, empty only
  /// where the source may leave it out, a phase name), timestamps strictly increasing with no
  /// gap above kMaxTraceGap_s. Throws std::invalid_argument naming `where`, the file line, the
  /// column and what was expected.
  TraceReader(const CsvTable& table, const std::string& where);
  /// The timestamp gaps the check found.
  const TraceGaps& gaps() const { return gaps_; }

  std::size_t rows() const { return table_.rows.size(); }

  /// Row i's controller input, bit for bit as the controller received it.
  controller::ControllerInput input(std::size_t i) const;
  /// Row i's command and the diagnostics the trace holds (the rest at their defaults), every
  /// diagnostics column read back through its schema entry.
  controller::ControllerOutput output(std::size_t i) const;
  /// Row i's simulation truth; none where the row has none (hardware).
  std::optional<TraceTruth> truth(std::size_t i) const;
  /// Row i's robot status; none where the row has none (simulation).
  std::optional<RobotStatus> robot(std::size_t i) const;

  /// The value of a numeric column in row i (NaN where empty); throws naming a missing column.
  double number(std::size_t i, const std::string& column) const;
  /// The raw fields of row i.
  const std::vector<std::string>& fields(std::size_t i) const { return table_.rows.at(i); }
  const CsvTable& table() const { return table_; }
  /// The file the trace came from, as the errors name it.
  const std::string& where() const { return where_; }

 private:
  void check_table();
  void check_cell(std::size_t row, std::size_t c, const TraceColumn& rule) const;
  void check_time();
  std::string at(std::size_t row, std::size_t c) const;  // "where line L, column C"
  std::size_t col(const std::string& name) const;
  double num(std::size_t i, std::size_t c) const;
  long long integer(std::size_t i, std::size_t c) const;

  const CsvTable& table_;
  std::string where_;
  // The diagnostics columns (their lists in controller/diagnostics.hpp): position in table_.
  std::vector<std::pair<std::size_t, const TraceColumn*>> diag_columns_;
  std::optional<std::size_t> phase_column_;  // the phase's name
  std::vector<const TraceColumn*> rules_;    // per table column; null for an unknown one
  TraceGaps gaps_;
};

/// A number as the trace writes it: empty is NaN; anything else must be a finite decimal
/// number in full (no hex, inf, nan or overflow; throws std::invalid_argument naming `where` and
/// the text).
double parse_trace_number(const std::string& text, const std::string& where);

}  // namespace wabench::trace
