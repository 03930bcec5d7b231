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

class TraceReader {
 public:
  /// Binds the columns of table (a trace of this schema); throws std::invalid_argument naming
  /// `where` and the first missing column.
  TraceReader(const CsvTable& table, const std::string& where);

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

 private:
  std::size_t col(const std::string& name) const;
  double num(std::size_t i, std::size_t c) const;
  long long integer(std::size_t i, std::size_t c) const;

  const CsvTable& table_;
  std::string where_;
  // The diagnostics columns (their lists in controller/diagnostics.hpp): position in table_.
  std::vector<std::pair<std::size_t, const TraceColumn*>> diag_columns_;
  std::optional<std::size_t> phase_column_;  // the phase's name
};

/// A number as the trace writes it: empty is NaN; anything else must parse whole (throws
/// std::invalid_argument naming `where` and the text).
double parse_trace_number(const std::string& text, const std::string& where);

}  // namespace wabench::trace
