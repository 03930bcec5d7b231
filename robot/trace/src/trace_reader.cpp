#include "robot/trace/trace_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// A trace is read in blocks of this many bytes: memory stays flat however long the run.
constexpr std::size_t kReadBlock = 1 << 20;

// A finite decimal number in full; false for anything else (the caller names the cell).
bool parse_finite(const std::string& text, double& v) {
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, v);
  return ec == std::errc() && end == last && std::isfinite(v);
}

}  // namespace

double parse_trace_number(const std::string& text, const std::string& where) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  double v = 0.0;
  if (!parse_finite(text, v))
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

TraceReader::TraceReader(const std::string& path) : where_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr)
    throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  check_header();
}

TraceReader::TraceReader(std::string_view text, const std::string& where)
    : where_(where), text_(text) {
  check_header();
}

TraceReader::~TraceReader() {
  if (file_ != nullptr) std::fclose(file_);
}

// The next line (without its end, CRLF read as LF) and where it starts; false at the end. A
// last line without its newline (a write torn by a kill) is no line.
bool TraceReader::read_line(std::string& line) {
  while (true) {
    const std::string_view data = file_ != nullptr ? std::string_view(buffer_) : text_;
    const std::size_t newline = data.find('\n', buffer_pos_);
    if (newline != std::string_view::npos) {
      next_.offset = buffer_offset_ + buffer_pos_;
      std::size_t stop = newline;
      if (stop > buffer_pos_ && data[stop - 1] == '\r') --stop;
      line.assign(data.substr(buffer_pos_, stop - buffer_pos_));
      buffer_pos_ = newline + 1;
      return true;
    }
    if (file_ == nullptr || eof_) return false;
    // Keep the unread part, read the next block.
    buffer_.erase(0, buffer_pos_);
    buffer_offset_ += buffer_pos_;
    buffer_pos_ = 0;
    const std::size_t old = buffer_.size();
    buffer_.resize(old + kReadBlock);
    const std::size_t n = std::fread(buffer_.data() + old, 1, kReadBlock, file_);
    buffer_.resize(old + n);
    if (n < kReadBlock) {
      if (std::ferror(file_) != 0)
        throw std::runtime_error("cannot read " + where_ + " (a folder, or a read error)");
      eof_ = true;
    }
  }
}

void TraceReader::seek(const Position& at) {
  if (file_ != nullptr) {
    if (std::fseek(file_, static_cast<long>(at.offset), SEEK_SET) != 0)
      throw std::runtime_error("cannot read " + where_ + ": " + std::strerror(errno));
    buffer_.clear();
    buffer_offset_ = at.offset;
    buffer_pos_ = 0;
    eof_ = false;
  } else {
    buffer_pos_ = static_cast<std::size_t>(at.offset);
  }
  next_ = at;
  rows_read_ = at.row;
  at_end_ = false;
  // A second reading neither recounts gaps nor compares with the row before the position.
  counting_gaps_ = false;
  last_time_text_.clear();
}

std::string TraceReader::at(std::size_t c) const {
  return where_ + " line " + std::to_string(current_.line) + ", column " + header_[c];
}

void TraceReader::check_header() {
  if (!read_line(line_))
    throw std::invalid_argument(where_ + " has no header line: expected a CSV file with a header");
  header_ = split_csv_line(line_);
  rules_.assign(header_.size(), nullptr);
  for (std::size_t c = 0; c < header_.size(); ++c) {
    const auto [it, fresh] = index_.emplace(header_[c], c);
    if (!fresh)
      throw std::invalid_argument(where_ + " line 1: column " + header_[c] +
                                  " appears twice (columns " + std::to_string(it->second + 1) +
                                  " and " + std::to_string(c + 1) + "): expected unique names");
  }
  // Every column this reader uses must be there: a trace of another schema fails here, not
  // in the middle of a replay.
  for (const auto& column : trace_columns()) {
    const auto c = find_column(column.name);
    if (!c && column.since_schema > kOldestReadableSchema) continue;
    if (!c)
      throw std::invalid_argument(where_ + ": no column " + column.name + " (a trace of schema " +
                                  std::to_string(kOldestReadableSchema) + " to " +
                                  std::to_string(kTraceSchemaVersion) +
                                  " is expected; re-record it with this version)");
    rules_[*c] = &column;
    if (column.store_number || column.store_integer) diag_columns_.emplace_back(*c, &column);
  }
  phase_column_ = find_column("phase");
  time_column_ = col("timestamp_s");
  values_.assign(header_.size(), std::numeric_limits<double>::quiet_NaN());
  next_.line = 2;
  next_.row = 0;
}

bool TraceReader::next() {
  if (at_end_) return false;
  if (!read_line(line_)) {
    at_end_ = true;
    if (rows_read_ == 0) throw std::invalid_argument(where_ + ": holds no rows");
    if (counting_gaps_ && !period_known_) settle_period();
    counting_gaps_ = false;
    return false;
  }
  current_ = next_;
  ++next_.line;
  ++next_.row;
  // Trace rows hold numbers and phase names: no quoting.
  std::size_t n = 0, start = 0;
  while (true) {
    const std::size_t comma = line_.find(',', start);
    if (n == fields_.size()) fields_.emplace_back();
    fields_[n++].assign(line_, start,
                        comma == std::string::npos ? std::string::npos : comma - start);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  fields_.resize(n);
  if (n != header_.size())
    throw std::invalid_argument(where_ + " line " + std::to_string(current_.line) + ": a row of " +
                                std::to_string(n) + " fields, the header has " +
                                std::to_string(header_.size()) + ": expected whole rows");
  for (std::size_t c = 0; c < n; ++c)
    if (rules_[c] != nullptr) check_cell(c, *rules_[c]);
  check_time();
  ++rows_read_;
  return true;
}

std::size_t TraceReader::read_to_end() {
  while (next()) {
  }
  return rows_read_;
}

void TraceReader::check_cell(std::size_t c, const TraceColumn& rule) {
  const std::string& text = fields_[c];
  values_[c] = std::numeric_limits<double>::quiet_NaN();
  if (text.empty()) {
    if (rule.may_be_empty) return;
    throw std::invalid_argument(at(c) + ": empty, expected a value");
  }
  if (!rule.number && !rule.integer) {  // the phase's name
    controller::Phase phase{};
    if (rule.name == "phase" && !controller::phase_from_name(text, phase))
      throw std::invalid_argument(at(c) + ": got '" + text + "', expected a phase name");
    return;
  }
  double v = 0.0;
  if (!parse_finite(text, v))
    throw std::invalid_argument(at(c) + ": got '" + text + "', expected a finite number");
  values_[c] = v;
  if (!rule.integral) return;
  if (v != std::floor(v) || v < static_cast<double>(rule.min_integer) ||
      v > static_cast<double>(rule.max_integer))
    throw std::invalid_argument(at(c) + ": got '" + text + "', expected a whole number " +
                                std::to_string(rule.min_integer) + " to " +
                                std::to_string(rule.max_integer));
}

// Timestamps strictly increasing; steps above 1.5 periods are gaps, counted, up to the limit.
// The period is the median of the first 1000 steps: until they are read, the steps wait.
void TraceReader::check_time() {
  const std::size_t c = time_column_;
  const double t = values_[c];
  if (!last_time_text_.empty()) {
    const double dt = t - last_time_;
    if (!(dt > 0.0))
      throw std::invalid_argument(at(c) + ": " + fields_[c] + " after " + last_time_text_ +
                                  ", expected increasing timestamps");
    if (dt > kMaxTraceGap_s)
      throw std::invalid_argument(at(c) + ": a gap of " + std::to_string(dt) +
                                  " s after the row before, expected at most " +
                                  std::to_string(kMaxTraceGap_s) + " s (a continuous recording)");
    if (counting_gaps_) {
      if (period_known_) {
        count_gap(dt, current_.line);
      } else {
        early_steps_.emplace_back(dt, current_.line);
        if (early_steps_.size() == 1000) settle_period();
      }
    }
  }
  last_time_ = t;
  last_time_text_ = fields_[c];
}

void TraceReader::settle_period() {
  std::vector<double> steps;
  for (const auto& [dt, line] : early_steps_) steps.push_back(dt);
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2),
                     steps.end());
    gaps_.period_s = steps[steps.size() / 2];
  }
  period_known_ = true;
  for (const auto& [dt, line] : early_steps_) count_gap(dt, line);
  early_steps_.clear();
  early_steps_.shrink_to_fit();
}

void TraceReader::count_gap(double dt, long line) {
  if (!(dt > 1.5 * gaps_.period_s)) return;
  ++gaps_.count;
  if (dt > gaps_.largest_s) {
    gaps_.largest_s = dt;
    gaps_.largest_line = line;
  }
}

std::optional<std::size_t> TraceReader::find_column(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::size_t TraceReader::column_index(const std::string& name) const {
  const auto c = find_column(name);
  if (!c) throw std::invalid_argument(where_ + ": no column " + name);
  return *c;
}

double TraceReader::num(std::size_t c) const {
  // The checked columns were parsed by next(); another one now.
  if (rules_[c] != nullptr && (rules_[c]->number || rules_[c]->integer)) return values_[c];
  return parse_trace_number(fields_.at(c), at(c));
}

double TraceReader::number(std::size_t column) const {
  if (column >= header_.size())
    throw std::invalid_argument(where_ + ": no column " + std::to_string(column));
  return num(column);
}

long long TraceReader::integer(std::size_t c) const {
  const double v = num(c);
  // 2^53: every whole double up to it is exact, and the cast is defined.
  if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 9007199254740992.0)
    throw std::invalid_argument(at(c) + ": got '" + fields_.at(c) + "', expected a whole number");
  return static_cast<long long>(v);
}

controller::ControllerInput TraceReader::input() const {
  controller::ControllerInput in;
  in.timestamp_s = num(col("timestamp_s"));
  for (int j = 0; j < 6; ++j) {
    in.q_rad[j] = num(col("q" + std::to_string(j) + "_rad"));
    in.qd_rad_per_s[j] = num(col("qd" + std::to_string(j) + "_rad_per_s"));
    in.tcp_pose_base[j] = num(col(std::string("tcp_") + kPose[j]));
    in.tcp_speed_base[j] = num(col(std::string("tcp_speed_") + kTwist[j]));
    in.ft_raw_wrench[j] = num(col(std::string("ft_raw_") + kWrench[j]));
  }
  for (int k = 0; k < 3; ++k)
    in.tool_accelerometer_m_per_s2[k] = num(col(std::string("accel_") + kXyz[k] + "_m_per_s2"));
  in.gripper.width_m = num(col("gripper_width_m"));
  in.gripper.moving = integer(col("gripper_moving")) != 0;
  in.gripper.object_detected = integer(col("gripper_object_detected")) != 0;
  return in;
}

controller::ControllerOutput TraceReader::output() const {
  controller::ControllerOutput out;
  for (int j = 0; j < 6; ++j) out.twist_base[j] = num(col(std::string("cmd_") + kTwist[j]));
  out.accel_m_per_s2 = num(col("cmd_accel_m_per_s2"));
  out.gripper.close = integer(col("cmd_gripper_close")) != 0;
  out.gripper.force_N = num(col("cmd_grip_force_N"));
  for (const auto& [c, column] : diag_columns_) {
    if (column->store_integer)
      column->store_integer(out.diag, integer(c));
    else
      column->store_number(out.diag, num(c));
  }
  // The phase by its name: the names stay, the numbers moved when phases were added (schema 5).
  if (phase_column_) {
    const std::string& name = fields_.at(*phase_column_);
    if (!controller::phase_from_name(name, out.diag.phase))
      throw std::invalid_argument(at(*phase_column_) + ": '" + name + "' is not a phase");
  }
  return out;
}

std::optional<TraceTruth> TraceReader::truth() const {
  if (fields_.at(col("true_mass_kg")).empty()) return std::nullopt;
  TraceTruth t;
  t.payload_mass_kg = num(col("true_mass_kg"));
  for (int k = 0; k < 3; ++k) {
    t.com_from_tcp_base_m[k] = num(col(std::string("true_com_") + kXyz[k] + "_m"));
    t.payload_com_base_m[k] = num(col(std::string("payload_com_") + kXyz[k] + "_m"));
  }
  t.slip_rotation_deg = num(col("slip_rotation_deg"));
  t.slip_translation_m = num(col("slip_translation_m"));
  if (const auto c = find_column("slip_rotation_after_lock_deg"))  // schema 5 on
    t.slip_rotation_after_lock_deg = num(*c);
  for (int j = 0; j < 6; ++j)
    t.wrench_sensor[j] = num(col(std::string("true_wrench_") + kWrench[j]));
  t.payload_held = integer(col("payload_held")) != 0;
  return t;
}

std::optional<RobotStatus> TraceReader::robot() const {
  // The hardware columns are written together: a row has a robot status when the first holds
  // a value. Each field as its type: a number, a whole number, or 0/1.
  bool present = true;
  bool first = true;
  RobotStatus r;
  const auto read = [&](const char* name, auto member, StatusSource, const char*) {
    using T = std::remove_reference_t<decltype(r.*member)>;
    const std::size_t c = col(name);
    if (first) present = !fields_.at(c).empty();
    first = false;
    if (!present) return;
    if constexpr (std::is_same_v<T, bool>)
      r.*member = integer(c) != 0;
    else if constexpr (std::is_integral_v<T>)
      r.*member = static_cast<T>(integer(c));
    else
      r.*member = num(c);
  };
  visit(read, controller::Fields<RobotStatus>{});
  if (!present) return std::nullopt;
  return r;
}

}  // namespace wabench::trace
