#include "robot/trace/trace_schema.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "robot/trace/csv.hpp"

namespace wabench::trace {
namespace {

using controller::Components;
using controller::ControllerDiagnostics;
using controller::ControllerInput;
using controller::ControllerOutput;
using controller::Vec3;
using controller::Vec6;

using Sample = TraceSample;
using Columns = std::vector<TraceColumn>;

const char* const kXyz[] = {"x", "y", "z"};
const char* const kPose[] = {"x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad"};
const char* const kTwist[] = {"vx_m_per_s",   "vy_m_per_s",   "vz_m_per_s",
                              "wx_rad_per_s", "wy_rad_per_s", "wz_rad_per_s"};
const char* const kWrench[] = {"fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"};

// The getters are the lambdas themselves (templates, not std::function), so a field costs one
// indirect call: a trace formats about 1.8 million of them per trial.
// An input or command value: always there.
template <typename Get>
void number(Columns& c, std::string name, std::string description, Get get) {
  c.push_back({std::move(name),
               std::move(description),
               [get](std::string& line, const Sample& s) { append_double(line, get(s)); },
               [get](const Sample& s, double& v) {
                 v = get(s);
                 return true;
               },
               {},
               {},
               {},
               1});
  c.back().may_be_empty = false;
}

// A flag of the input or the command: 0 or 1, always there.
template <typename Get>
void flag(Columns& c, std::string name, std::string description, Get get) {
  c.push_back({std::move(name),
               std::move(description),
               [get](std::string& line, const Sample& s) { append_int(line, get(s)); },
               {},
               [get](const Sample& s) { return static_cast<long long>(get(s)); },
               {},
               {},
               1});
  TraceColumn& t = c.back();
  t.may_be_empty = false;
  t.integral = true;
  t.min_integer = 0;
  t.max_integer = 1;
}

// The whole numbers a field of type T holds.
template <typename T>
void integer_range(TraceColumn& t) {
  t.integral = true;
  if constexpr (std::is_same_v<T, bool>) {
    t.min_integer = 0;
    t.max_integer = 1;
  } else if constexpr (std::is_same_v<T, controller::Phase>) {
    t.min_integer = 0;
    t.max_integer = controller::kPhaseCount - 1;
  } else if constexpr (std::is_enum_v<T>) {
    t.min_integer = 0;
  } else if constexpr (sizeof(T) <= 4) {
    t.min_integer = static_cast<long long>(std::numeric_limits<T>::min());
    t.max_integer = static_cast<long long>(std::numeric_limits<T>::max());
  }
}

// A column present only when `present` holds; empty otherwise.
template <typename Present, typename Get>
void optional_number(Columns& c, std::string name, std::string description, Present present,
                     Get get) {
  c.push_back({std::move(name),
               std::move(description),
               [present, get](std::string& line, const Sample& s) {
                 if (present(s)) append_double(line, get(s));
               },
               [present, get](const Sample& s, double& v) {
                 if (!present(s)) return false;
                 v = get(s);
                 return true;
               },
               {},
               {},
               {},
               1});
}

template <typename Get>
void vector_of(Columns& c, const std::string& prefix, const char* const (&suffixes)[6],
               const std::string& description, Get get) {
  for (int i = 0; i < 6; ++i)
    number(c, prefix + "_" + suffixes[i], description + " (" + suffixes[i] + ")",
           [get, i](const Sample& s) { return get(s)[i]; });
}

template <typename Get>
void vec3(Columns& c, const std::string& prefix, const std::string& unit,
          const std::string& description, Get get) {
  for (int i = 0; i < 3; ++i)
    number(c, prefix + "_" + kXyz[i] + unit, description + " (" + kXyz[i] + ")",
           [get, i](const Sample& s) { return get(s)[i]; });
}

const ControllerDiagnostics& diag(const Sample& s) {
  return s.output->diag;
}

// Where a record sits in the diagnostics: the diagnostics themselves, or one of their records.
struct Whole {
  const ControllerDiagnostics& operator()(const ControllerDiagnostics& d) const { return d; }
  ControllerDiagnostics& operator()(ControllerDiagnostics& d) const { return d; }
};
template <typename Record>
struct Part {
  Record ControllerDiagnostics::*record;
  const Record& operator()(const ControllerDiagnostics& d) const { return d.*record; }
  Record& operator()(ControllerDiagnostics& d) const { return d.*record; }
};

// The columns of a record's field list (controller/diagnostics.hpp), each with its getter and
// the store the reader uses. A getter is a lambda holding the member pointers, as the other
// columns' getters are.
template <typename Access>
class DiagColumns {
 public:
  DiagColumns(Columns& c, Access access, int since_schema = 1)
      : c_(c), access_(access), since_(since_schema) {}

  template <typename Record, typename T>
  void operator()(const char* stem, T Record::*member, const char* unit, const char* description,
                  Components components = Components::kAxes) {
    const Access access = access_;
    if constexpr (std::is_same_v<T, double>) {
      add_number(
          std::string(stem) + unit, description,
          [access, member](const Sample& s) { return access(diag(s)).*member; },
          [access, member](ControllerDiagnostics& d, double v) { access(d).*member = v; });
    } else if constexpr (std::is_same_v<T, Vec3>) {
      for (int i = 0; i < 3; ++i) {
        const std::string component = components == Components::kAxes ? kXyz[i] : std::to_string(i);
        add_number(
            std::string(stem) + (components == Components::kAxes ? "_" : "") + component + unit,
            std::string(description) + " (" + component + ")",
            [access, member, i](const Sample& s) { return (access(diag(s)).*member)[i]; },
            [access, member, i](ControllerDiagnostics& d, double v) {
              (access(d).*member)[i] = v;
            });
      }
    } else {
      c_.push_back({std::string(stem) + unit,
                    description,
                    [access, member](std::string& line, const Sample& s) {
                      append_int(line, static_cast<long long>(access(diag(s)).*member));
                    },
                    {},
                    [access, member](const Sample& s) {
                      return static_cast<long long>(access(diag(s)).*member);
                    },
                    {},
                    [access, member](ControllerDiagnostics& d, long long v) {
                      access(d).*member = static_cast<T>(v);
                    },
                    since_});
      c_.back().may_be_empty = false;
      integer_range<T>(c_.back());
    }
  }

 private:
  template <typename Get, typename Store>
  void add_number(std::string name, std::string description, Get get, Store store) {
    c_.push_back({std::move(name),
                  std::move(description),
                  [get](std::string& line, const Sample& s) { append_double(line, get(s)); },
                  [get](const Sample& s, double& v) {
                    v = get(s);
                    return true;
                  },
                  {},
                  store,
                  {},
                  since_});
  }

  Columns& c_;
  Access access_;
  int since_;
};

// The schema that added a record's columns: a trace of an earlier one is read without them.
template <typename Record>
constexpr int record_since_schema() {
  if constexpr (std::is_same_v<Record, controller::CreepDiagnostics>)
    return 6;
  else if constexpr (std::is_same_v<Record, controller::SensorDiagnostics> ||
                     std::is_same_v<Record, controller::GripDiagnostics>)
    return 5;
  else
    return 1;
}

template <typename Record, typename List>
void add_record(Columns& c, Record ControllerDiagnostics::*record, List fields) {
  DiagColumns<Part<Record>> add(c, Part<Record>{record}, record_since_schema<Record>());
  visit(add, fields);
}

// Every field of every estimator record, in the records' order.
void record_columns(Columns& c) {
  auto record = [&c](auto member, auto fields) { add_record(c, member, fields); };
  controller::visit_records(record);
}

// One status field of the diagnostics (their list's column `column`), where the schema puts it.
void status_column(Columns& c, const std::string& column) {
  DiagColumns<Whole> add(c, Whole{});
  bool found = false;
  auto pick = [&](const char* stem, auto member, const char* unit, const char* description,
                  Components components = Components::kAxes) {
    if (std::string(stem) + unit != column) return;
    add(stem, member, unit, description, components);
    found = true;
  };
  visit(pick, controller::Fields<ControllerDiagnostics>{});
  if (!found) throw std::logic_error("trace schema: no diagnostics field " + column);
}

// Counts and indices the type allows negative or larger: their own ranges. The time and the
// phase are always there.
void restrict_counts(Columns& c) {
  for (TraceColumn& t : c) {
    const std::string& n = t.name;
    if (n == "time_s" || n == "phase") t.may_be_empty = false;
    if (!t.integral) continue;
    if (n == "layer" || n == "periods_this_step" || n == "missed_periods" ||
        (n.size() > 8 && n.compare(n.size() - 8, 8, "_samples") == 0))
      t.min_integer = 0;
    if (n == "com_rank") {
      t.min_integer = 0;
      t.max_integer = 3;
    }
  }
}

Columns build() {
  Columns c;
  status_column(c, "time_s");
  number(c, "timestamp_s", "robot timestamp of the input package [s]",
         [](const Sample& s) { return s.input->timestamp_s; });
  c.push_back(
      {"phase",
       "task phase name (controller::phase_name)",
       [](std::string& line, const Sample& s) { line += controller::phase_name(diag(s).phase); },
       {},
       {},
       {},
       {}});
  status_column(c, "phase_id");
  status_column(c, "layer");

  // Controller input, as RTDE gives it.
  for (int j = 0; j < 6; ++j) {
    number(c, "q" + std::to_string(j) + "_rad", "actual_q joint " + std::to_string(j),
           [j](const Sample& s) { return s.input->q_rad[j]; });
  }
  for (int j = 0; j < 6; ++j) {
    number(c, "qd" + std::to_string(j) + "_rad_per_s", "actual_qd joint " + std::to_string(j),
           [j](const Sample& s) { return s.input->qd_rad_per_s[j]; });
  }
  vector_of(c, "tcp", kPose, "actual_TCP_pose, base frame, rotation vector",
            [](const Sample& s) { return s.input->tcp_pose_base; });
  vector_of(c, "tcp_speed", kTwist, "actual_TCP_speed, base frame",
            [](const Sample& s) { return s.input->tcp_speed_base; });
  vector_of(c, "ft_raw", kWrench, "ft_raw_wrench as received, about the sensor origin",
            [](const Sample& s) { return s.input->ft_raw_wrench; });
  vec3(c, "accel", "_m_per_s2", "tool accelerometer, specific force, sensor frame",
       [](const Sample& s) { return s.input->tool_accelerometer_m_per_s2; });
  number(c, "gripper_width_m", "finger opening [m]",
         [](const Sample& s) { return s.input->gripper.width_m; });
  flag(c, "gripper_moving", "fingers in motion (0/1)",
       [](const Sample& s) { return s.input->gripper.moving ? 1 : 0; });
  flag(c, "gripper_object_detected", "fingers stopped on an object (0/1)",
       [](const Sample& s) { return s.input->gripper.object_detected ? 1 : 0; });

  // Controller output.
  vector_of(c, "cmd", kTwist, "speedl twist commanded, base frame",
            [](const Sample& s) { return s.output->twist_base; });
  number(c, "cmd_accel_m_per_s2", "speedl acceleration argument",
         [](const Sample& s) { return s.output->accel_m_per_s2; });
  flag(c, "cmd_gripper_close", "gripper commanded closed (0/1)",
       [](const Sample& s) { return s.output->gripper.close ? 1 : 0; });
  number(c, "cmd_grip_force_N", "grip force commanded [N]",
         [](const Sample& s) { return s.output->gripper.force_N; });

  // Diagnostics: the estimators' records, then the fault and warning bits.
  record_columns(c);
  status_column(c, "faults");
  status_column(c, "warnings");

  // Simulation ground truth (empty on hardware).
  const auto sim = [](const Sample& s) { return s.truth != nullptr; };
  optional_number(c, "true_mass_kg", "simulation: payload mass [kg]", sim,
                  [](const Sample& s) { return s.truth->payload_mass_kg; });
  for (int i = 0; i < 3; ++i) {
    optional_number(
        c, std::string("true_com_") + kXyz[i] + "_m",
        std::string("simulation: true CoM offset r from the TCP, base (") + kXyz[i] + ")", sim,
        [i](const Sample& s) { return s.truth->com_from_tcp_base_m[i]; });
  }
  for (int i = 0; i < 3; ++i) {
    optional_number(c, std::string("payload_com_") + kXyz[i] + "_m",
                    std::string("simulation: payload CoM position, base (") + kXyz[i] + ")", sim,
                    [i](const Sample& s) { return s.truth->payload_com_base_m[i]; });
  }
  optional_number(c, "slip_rotation_deg", "simulation: payload rotation in the grasp since closing",
                  sim, [](const Sample& s) { return s.truth->slip_rotation_deg; });
  optional_number(c, "slip_translation_m",
                  "simulation: payload translation in the grasp since closing", sim,
                  [](const Sample& s) { return s.truth->slip_translation_m; });
  optional_number(c, "slip_rotation_after_lock_deg",
                  "simulation: payload rotation in the grasp since the CoM lock, else empty", sim,
                  [](const Sample& s) { return s.truth->slip_rotation_after_lock_deg; });
  c.back().since_schema = 5;
  for (int i = 0; i < 6; ++i) {
    optional_number(c, std::string("true_wrench_") + kWrench[i],
                    std::string("simulation: noise-free wrench on the robot, sensor frame (") +
                        kWrench[i] + ")",
                    sim, [i](const Sample& s) { return s.truth->wrench_sensor[i]; });
  }
  optional_number(c, "payload_held", "simulation: payload touches both pads (0/1)", sim,
                  [](const Sample& s) { return s.truth->payload_held ? 1.0 : 0.0; });
  integer_range<bool>(c.back());

  // Hardware robot status (empty in simulation).
  const auto hw = [](const Sample& s) { return s.robot != nullptr; };
  const auto status_column = [&](const char* name, auto member, StatusSource,
                                 const char* description) {
    optional_number(c, name, description, hw,
                    [member](const Sample& s) { return static_cast<double>(s.robot->*member); });
    using T = std::remove_reference_t<decltype(std::declval<RobotStatus&>().*member)>;
    if constexpr (!std::is_floating_point_v<T>) integer_range<T>(c.back());
  };
  visit(status_column, controller::Fields<RobotStatus>{});
  restrict_counts(c);
  return c;
}

}  // namespace

const std::vector<TraceColumn>& trace_columns() {
  static const std::vector<TraceColumn> columns = build();
  return columns;
}

std::vector<std::string> trace_header() {
  std::vector<std::string> names;
  for (const auto& c : trace_columns()) names.push_back(c.name);
  return names;
}

void append_trace_row(std::string& line, const TraceSample& sample) {
  const auto& columns = trace_columns();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) line += ',';
    columns[i].append(line, sample);
  }
}

char* TraceRowWriter::reserve(char* out, std::size_t bytes) {
  const std::size_t at = static_cast<std::size_t>(out - buffer_.data());
  if (buffer_.size() - at < bytes) buffer_.resize(std::max(2 * buffer_.size(), at + bytes));
  return buffer_.data() + at;
}

void TraceRowWriter::append_row(const TraceSample& sample) {
  const auto& columns = trace_columns();
  fields_.resize(columns.size());
  // A field is written in place with room for kDoubleScratchChars, and a repeated one copied as
  // a whole kMaxDoubleChars block: fixed-size copies, the end moved by the text's length.
  constexpr std::size_t kRoom = kDoubleScratchChars + 1;
  char* out = reserve(buffer_.data() + used_, columns.size() * kRoom + 1);
  changed_.clear();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) *out++ = ',';
    const TraceColumn& column = columns[i];
    Field& f = fields_[i];
    double number = 0.0;
    long long integer = 0;
    std::uint64_t bits = 0;
    if (column.number) {
      if (!column.number(sample, number)) continue;  // empty field
      std::memcpy(&bits, &number, sizeof bits);
    } else if (column.integer) {
      integer = column.integer(sample);
      bits = static_cast<std::uint64_t>(integer);
    } else {
      scratch_.clear();
      column.append(scratch_, sample);
      out = reserve(out, scratch_.size() + (columns.size() - i) * kRoom + 1);
      out = std::copy(scratch_.begin(), scratch_.end(), out);
      continue;
    }
    if (f.valid && f.bits == bits) {
      std::memcpy(out, f.text, kMaxDoubleChars);
      out += f.size;
      continue;
    }
    char* end = column.number ? format_double(out, out + kDoubleScratchChars, number)
                              : std::to_chars(out, out + kMaxDoubleChars, integer).ptr;
    f.size = static_cast<unsigned char>(end - out);
    f.bits = bits;
    f.valid = true;
    changed_.push_back({i, static_cast<std::size_t>(out - buffer_.data())});
    out = end;
  }
  *out++ = '\n';
  used_ = static_cast<std::size_t>(out - buffer_.data());
  // The new texts are kept from the block once the row is written, not as each is formatted
  // (reading back bytes just stored stalls the copy).
  for (const auto& [column, at] : changed_)
    std::memcpy(fields_[column].text, buffer_.data() + at, kMaxDoubleChars);
}

}  // namespace wabench::trace
