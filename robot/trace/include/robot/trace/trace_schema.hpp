#pragma once
/// The time-series trace written at the control rate by `wabench run` (simulation) and by the
/// UR5e runner (hardware): one schema for both, so the same plots and comparisons read either.
/// Simulation-only ground truth and hardware-only robot status are columns too, left empty where
/// a source has no value.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "controller/controller.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::trace {

inline constexpr int kTraceSchemaVersion = 6;

/// Ground truth a simulator knows (metrics only; never fed to the controller).
struct TraceTruth {
  double payload_mass_kg = 0.0;
  controller::Vec3 com_from_tcp_base_m = controller::Vec3::Zero();  ///< true r [m]
  controller::Vec3 payload_com_base_m = controller::Vec3::Zero();   ///< payload CoM position [m]
  double slip_rotation_deg = 0.0;   ///< payload rotation relative to the pads since the grasp
  double slip_translation_m = 0.0;  ///< payload translation relative to the pads since the grasp
  /// payload rotation relative to the pads since the controller locked its CoM estimate (NaN
  /// before): a turn before the lock is in the estimate, one after it is not
  double slip_rotation_after_lock_deg = controller::kNoValue;
  controller::Vec6 wrench_sensor = controller::Vec6::Zero();  ///< noise-free wrench on the robot
  bool payload_held = false;                                  ///< payload in contact with both pads
};

/// What a real controller reports beside the controller input (hardware only).
struct RobotStatus {
  double speed_scaling = 1.0;  ///< speed_scaling; below 1 the arm moves slower than commanded
  int robot_mode = 0;          ///< robot_mode (7 = running)
  int safety_mode = 0;         ///< safety_mode (1 = normal)
  int echoed_counter = 0;      ///< sequence counter echoed by the robot program
  /// The robot program runs and executes commands; until it does, the runner resets the
  /// controller before each step (a replay does the same).
  bool program_running = false;
};

/// Where a RobotStatus field comes from: an RTDE output of the field's own name (the runner's
/// output recipe holds it, bound by that name and its type in the RTDE field table, and reads it
/// each cycle), or the runner's own reading of its registers.
enum class StatusSource { kRtdeOutput, kRunner };

/// RobotStatus's field list, in trace column order: v(column, member, source, description). The
/// runner's recipe and reading of the kRtdeOutput fields, the trace's hardware columns and their
/// reading back all come from it.
template <typename V>
void visit(V& v, controller::Fields<RobotStatus>) {
  using R = RobotStatus;
  using S = StatusSource;
  v("speed_scaling", &R::speed_scaling, S::kRtdeOutput, "hardware: speed_scaling");
  v("robot_mode", &R::robot_mode, S::kRtdeOutput, "hardware: robot_mode");
  v("safety_mode", &R::safety_mode, S::kRtdeOutput, "hardware: safety_mode");
  v("echoed_counter", &R::echoed_counter, S::kRunner,
    "hardware: sequence counter echoed by the robot program");
  v("program_running", &R::program_running, S::kRunner,
    "hardware: the robot program executes commands (0/1); before, the runner resets the "
    "controller each cycle");
}

/// One row's sources; truth and robot may be null.
struct TraceSample {
  const controller::ControllerInput* input = nullptr;
  const controller::ControllerOutput* output = nullptr;
  const TraceTruth* truth = nullptr;
  const RobotStatus* robot = nullptr;
};

struct TraceColumn {
  std::string name;         ///< CSV header, unit as suffix
  std::string description;  ///< one line for results/README.md
  std::function<void(std::string&, const TraceSample&)> append;
  /// numeric columns: their value, false where the field stays empty; unset for the others
  std::function<bool(const TraceSample&, double&)> number;
  /// integer columns: their value; unset for the others
  std::function<long long(const TraceSample&)> integer;
  /// diagnostics columns (controller/diagnostics.hpp's lists): put a value read back where it
  /// came from, store_number for numeric columns, store_integer for integer ones; unset for
  /// the others
  std::function<void(controller::ControllerDiagnostics&, double)> store_number;
  std::function<void(controller::ControllerDiagnostics&, long long)> store_integer;
  /// The trace schema that added the column: a trace of an earlier schema may lack it (its
  /// reader leaves the value as constructed).
  int since_schema = 1;
  /// What its cells may hold, as TraceReader checks them: empty (a value the source leaves
  /// out: a NaN diagnostic, the truth on hardware, the robot status in simulation) or not;
  /// for an integral column a whole number in [min_integer, max_integer], else a finite
  /// number (text columns: their own rule).
  bool may_be_empty = true;
  bool integral = false;
  long long min_integer = -(1LL << 53);
  long long max_integer = 1LL << 53;
};

/// Every column, in file order.
const std::vector<TraceColumn>& trace_columns();

/// The header names.
std::vector<std::string> trace_header();

/// Appends one row (no newline) for sample.
void append_trace_row(std::string& line, const TraceSample& sample);

/// Writes rows as append_trace_row does, byte for byte, into a block of whole rows, keeping each
/// numeric field's last value and text: a value equal (bit for bit) to the row before's is not
/// formatted again (about 40 % of a trial's fields). One writer per trace.
class TraceRowWriter {
 public:
  /// Appends one row and its newline to the block.
  void append_row(const TraceSample& sample);
  /// The rows appended since the last clear_block().
  std::string_view block() const { return {buffer_.data(), used_}; }
  void clear_block() { used_ = 0; }

 private:
  struct Field {
    std::uint64_t bits = 0;
    bool valid = false;
    unsigned char size = 0;
    char text[kMaxDoubleChars];
  };
  char* reserve(char* out, std::size_t bytes);
  std::vector<Field> fields_;
  std::vector<std::pair<std::size_t, std::size_t>> changed_;  // column, its text's offset
  std::vector<char> buffer_;  // the block; only its first used_ bytes are rows
  std::size_t used_ = 0;
  std::string scratch_;  // a text column's field
};

}  // namespace wabench::trace
