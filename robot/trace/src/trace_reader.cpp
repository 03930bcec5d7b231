#include "robot/trace/trace_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace wabench::trace {
namespace {

const char* const kXyz[] = {"x", "y", "z"};
const char* const kPose[] = {"x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad"};
const char* const kTwist[] = {"vx_m_per_s",   "vy_m_per_s",   "vz_m_per_s",
                              "wx_rad_per_s", "wy_rad_per_s", "wz_rad_per_s"};
const char* const kWrench[] = {"fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"};

}  // namespace

double parse_trace_number(const std::string& text, const std::string& where) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  double v = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || end != last || !std::isfinite(v))
    throw std::invalid_argument(where + ": got '" + text + "', expected a finite number");
  return v;
}

std::string trace_gaps_text(const TraceGaps& gaps) {
  if (gaps.count == 0) return "trace: no timestamp gaps";
  char text[160];
  std::snprintf(text, sizeof text,
                "trace: %ld timestamp gap(s) (missed packages), the largest %.3f s before line %ld",
                gaps.count, gaps.largest_s, gaps.largest_line);
  return text;
}

TraceReader::TraceReader(const CsvTable& table, const std::string& where)
    : table_(table), where_(where) {
  // Every column this reader uses must be there: a trace of another schema fails here, not
  // in the middle of a replay.
  for (const auto& column : trace_columns()) {
    const auto c = table.find_column(column.name);
    if (!c && column.since_schema > kOldestReadableSchema) continue;
    if (!c)
      throw std::invalid_argument(where + ": no column " + column.name + " (a trace of schema " +
                                  std::to_string(kOldestReadableSchema) + " to " +
                                  std::to_string(kTraceSchemaVersion) +
                                  " is expected; re-record it with this version)");
    if (column.store_number || column.store_integer) diag_columns_.emplace_back(*c, &column);
  }
  phase_column_ = table.find_column("phase");
  check_table();
}

std::string TraceReader::at(std::size_t row, std::size_t c) const {
  return where_ + " line " + std::to_string(row + 2) + ", column " + table_.header[c];
}

void TraceReader::check_table() {
  const std::vector<std::string>& header = table_.header;
  rules_.assign(header.size(), nullptr);
  for (std::size_t c = 0; c < header.size(); ++c) {
    for (std::size_t d = 0; d < c; ++d)
      if (header[d] == header[c])
        throw std::invalid_argument(where_ + " line 1: column " + header[c] +
                                    " appears twice (columns " + std::to_string(d + 1) + " and " +
                                    std::to_string(c + 1) + "): expected unique names");
    for (const auto& column : trace_columns())
      if (column.name == header[c]) rules_[c] = &column;
  }
  if (table_.first_bad_line > 0)
    throw std::invalid_argument(where_ + " line " + std::to_string(table_.first_bad_line) +
                                ": a row of another field count than the header's " +
                                std::to_string(header.size()) + ": expected whole rows");
  if (table_.rows.empty()) throw std::invalid_argument(where_ + ": holds no rows");
  for (std::size_t i = 0; i < table_.rows.size(); ++i)
    for (std::size_t c = 0; c < header.size(); ++c)
      if (rules_[c] != nullptr) check_cell(i, c, *rules_[c]);
  check_time();
}

void TraceReader::check_cell(std::size_t row, std::size_t c, const TraceColumn& rule) const {
  const std::string& text = table_.rows[row][c];
  if (text.empty()) {
    if (rule.may_be_empty) return;
    throw std::invalid_argument(at(row, c) + ": empty, expected a value");
  }
  if (!rule.number && !rule.integer) {  // the phase's name
    controller::Phase phase{};
    if (rule.name == "phase" && !controller::phase_from_name(text, phase))
      throw std::invalid_argument(at(row, c) + ": got '" + text + "', expected a phase name");
    return;
  }
  const double v = parse_trace_number(text, at(row, c));
  if (!rule.integral) return;
  if (v != std::floor(v) || v < static_cast<double>(rule.min_integer) ||
      v > static_cast<double>(rule.max_integer))
    throw std::invalid_argument(at(row, c) + ": got '" + text + "', expected a whole number " +
                                std::to_string(rule.min_integer) + " to " +
                                std::to_string(rule.max_integer));
}

// Timestamps strictly increasing; steps above 1.5 periods are gaps, counted, up to the limit.
void TraceReader::check_time() {
  const std::size_t c = col("timestamp_s");
  const std::size_t n = table_.rows.size();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = num(i, c);
  std::vector<double> steps;
  for (std::size_t i = 1; i < n && steps.size() < 1000; ++i) steps.push_back(t[i] - t[i - 1]);
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2),
                     steps.end());
    gaps_.period_s = steps[steps.size() / 2];
  }
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = t[i] - t[i - 1];
    if (!(dt > 0.0))
      throw std::invalid_argument(at(i, c) + ": " + table_.rows[i][c] + " after " +
                                  table_.rows[i - 1][c] + ", expected increasing timestamps");
    if (dt > kMaxTraceGap_s)
      throw std::invalid_argument(at(i, c) + ": a gap of " + std::to_string(dt) +
                                  " s after the row before, expected at most " +
                                  std::to_string(kMaxTraceGap_s) + " s (a continuous recording)");
    if (dt > 1.5 * gaps_.period_s) {
      ++gaps_.count;
      if (dt > gaps_.largest_s) {
        gaps_.largest_s = dt;
        gaps_.largest_line = static_cast<long>(i) + 2;
      }
    }
  }
}

std::size_t TraceReader::col(const std::string& name) const {
  const auto c = table_.find_column(name);
  if (!c) throw std::invalid_argument(where_ + ": no column " + name);
  return *c;
}

double TraceReader::num(std::size_t i, std::size_t c) const {
  return parse_trace_number(table_.rows.at(i).at(c), at(i, c));
}

long long TraceReader::integer(std::size_t i, std::size_t c) const {
  const double v = num(i, c);
  // 2^53: every whole double up to it is exact, and the cast is defined.
  if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 9007199254740992.0)
    throw std::invalid_argument(at(i, c) + ": got '" + table_.rows.at(i).at(c) +
                                "', expected a whole number");
  return static_cast<long long>(v);
}

double TraceReader::number(std::size_t i, const std::string& column) const {
  return num(i, col(column));
}

controller::ControllerInput TraceReader::input(std::size_t i) const {
  controller::ControllerInput in;
  in.timestamp_s = num(i, col("timestamp_s"));
  for (int j = 0; j < 6; ++j) {
    in.q_rad[j] = num(i, col("q" + std::to_string(j) + "_rad"));
    in.qd_rad_per_s[j] = num(i, col("qd" + std::to_string(j) + "_rad_per_s"));
    in.tcp_pose_base[j] = num(i, col(std::string("tcp_") + kPose[j]));
    in.tcp_speed_base[j] = num(i, col(std::string("tcp_speed_") + kTwist[j]));
    in.ft_raw_wrench[j] = num(i, col(std::string("ft_raw_") + kWrench[j]));
  }
  for (int k = 0; k < 3; ++k)
    in.tool_accelerometer_m_per_s2[k] = num(i, col(std::string("accel_") + kXyz[k] + "_m_per_s2"));
  in.gripper.width_m = num(i, col("gripper_width_m"));
  in.gripper.moving = integer(i, col("gripper_moving")) != 0;
  in.gripper.object_detected = integer(i, col("gripper_object_detected")) != 0;
  return in;
}

controller::ControllerOutput TraceReader::output(std::size_t i) const {
  controller::ControllerOutput out;
  for (int j = 0; j < 6; ++j) out.twist_base[j] = num(i, col(std::string("cmd_") + kTwist[j]));
  out.accel_m_per_s2 = num(i, col("cmd_accel_m_per_s2"));
  out.gripper.close = integer(i, col("cmd_gripper_close")) != 0;
  out.gripper.force_N = num(i, col("cmd_grip_force_N"));
  for (const auto& [c, column] : diag_columns_) {
    if (column->store_integer)
      column->store_integer(out.diag, integer(i, c));
    else
      column->store_number(out.diag, num(i, c));
  }
  // The phase by its name: the names stay, the numbers moved when phases were added (schema 5).
  if (phase_column_) {
    const std::string& name = table_.rows.at(i).at(*phase_column_);
    if (!controller::phase_from_name(name, out.diag.phase))
      throw std::invalid_argument(where_ + " row " + std::to_string(i + 1) + " phase: '" + name +
                                  "' is not a phase");
  }
  return out;
}

std::optional<TraceTruth> TraceReader::truth(std::size_t i) const {
  if (table_.rows.at(i).at(col("true_mass_kg")).empty()) return std::nullopt;
  TraceTruth t;
  t.payload_mass_kg = num(i, col("true_mass_kg"));
  for (int k = 0; k < 3; ++k) {
    t.com_from_tcp_base_m[k] = num(i, col(std::string("true_com_") + kXyz[k] + "_m"));
    t.payload_com_base_m[k] = num(i, col(std::string("payload_com_") + kXyz[k] + "_m"));
  }
  t.slip_rotation_deg = num(i, col("slip_rotation_deg"));
  t.slip_translation_m = num(i, col("slip_translation_m"));
  if (const auto c = table_.find_column("slip_rotation_after_lock_deg"))  // schema 5 on
    t.slip_rotation_after_lock_deg = num(i, *c);
  for (int j = 0; j < 6; ++j)
    t.wrench_sensor[j] = num(i, col(std::string("true_wrench_") + kWrench[j]));
  t.payload_held = integer(i, col("payload_held")) != 0;
  return t;
}

std::optional<RobotStatus> TraceReader::robot(std::size_t i) const {
  // The hardware columns are written together: a row has a robot status when the first holds
  // a value. Each field as its type: a number, a whole number, or 0/1.
  bool present = true;
  bool first = true;
  RobotStatus r;
  const auto read = [&](const char* name, auto member, StatusSource, const char*) {
    using T = std::remove_reference_t<decltype(r.*member)>;
    const std::size_t c = col(name);
    if (first) present = !table_.rows.at(i).at(c).empty();
    first = false;
    if (!present) return;
    if constexpr (std::is_same_v<T, bool>)
      r.*member = integer(i, c) != 0;
    else if constexpr (std::is_integral_v<T>)
      r.*member = static_cast<T>(integer(i, c));
    else
      r.*member = num(i, c);
  };
  visit(read, controller::Fields<RobotStatus>{});
  if (!present) return std::nullopt;
  return r;
}

}  // namespace wabench::trace
