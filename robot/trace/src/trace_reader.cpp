#include "robot/trace/trace_reader.hpp"

#include <cerrno>
#include <cmath>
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
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size())
    throw std::invalid_argument(where + ": '" + text + "' is not a number");
  return v;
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
}

std::size_t TraceReader::col(const std::string& name) const {
  const auto c = table_.find_column(name);
  if (!c) throw std::invalid_argument(where_ + ": no column " + name);
  return *c;
}

double TraceReader::num(std::size_t i, std::size_t c) const {
  return parse_trace_number(table_.rows.at(i).at(c),
                            where_ + " row " + std::to_string(i + 1) + " " + table_.header[c]);
}

long long TraceReader::integer(std::size_t i, std::size_t c) const {
  const double v = num(i, c);
  if (!std::isfinite(v) || v != std::floor(v))
    throw std::invalid_argument(where_ + " row " + std::to_string(i + 1) + " " + table_.header[c] +
                                ": expected a whole number");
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
