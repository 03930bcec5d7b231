#pragma once
// Shared by the runner's end-to-end and fault tests: the virtual UR5e's trial config
// (sweeps/virtual_ur5e.json, the representative trial), a per-cycle recorder of what the robot
// saw, and trace checks.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/runner/register_map.hpp"
#include "robot/trace/csv.hpp"

namespace wabench::harness::test {

/// sweeps/virtual_ur5e.json with its relative paths made absolute (tests write it elsewhere).
inline nlohmann::json virtual_ur5e_config() {
  nlohmann::json j = config::read_json_file(WABENCH_SOURCE_DIR "/sweeps/virtual_ur5e.json");
  auto& preamble = j["runner"]["gripper"]["urcap_preamble_file"];
  preamble = (std::filesystem::path(WABENCH_SOURCE_DIR "/sweeps") / preamble.get<std::string>())
                 .lexically_normal()
                 .string();
  return j;
}

/// A fresh, empty folder under the test's working directory.
inline std::string fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::current_path() / "e2e_runs" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// What the robot saw in one cycle.
struct CycleSample {
  long long cycle = 0;
  double timestamp_s = 0.0;
  std::int32_t mode = 0;       ///< input_int_register_25 as the program read it (RobotMode)
  std::int32_t counter = 0;    ///< input_int_register_24
  double speed_m_per_s = 0.0;  ///< |actual_TCP_speed| linear, end of the cycle
  ProgramStatus program = ProgramStatus::kNone;
  bool protective_stop = false;
};

/// Records every cycle from the server's observer (preallocated: the cycle thread does not
/// allocate); thread-safe.
class CycleRecorder {
 public:
  CycleRecorder() { samples_.reserve(200000); }
  void add(const CycleRecord& r) {
    CycleSample s;
    s.cycle = r.cycle;
    s.timestamp_s = r.timestamp_s;
    s.mode = r.inputs->values.int_registers[runner::kModeRegister];
    s.counter = r.inputs->values.int_registers[runner::kCounterRegister];
    s.speed_m_per_s = r.snapshot->actual_tcp_speed_base.head<3>().norm();
    s.program = r.program;
    s.protective_stop = r.protective_stop;
    const std::lock_guard<std::mutex> lock(mutex_);
    if (samples_.size() < samples_.capacity()) samples_.push_back(s);
  }
  std::vector<CycleSample> samples() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<CycleSample> samples_;
};

/// Index of the first sample at or after `from` for which `pred` holds, or -1.
template <typename Pred>
long first_from(const std::vector<CycleSample>& s, long from, Pred pred) {
  for (long i = std::max(from, 0L); i < static_cast<long>(s.size()); ++i)
    if (pred(s[static_cast<std::size_t>(i)])) return i;
  return -1;
}

/// Index of the sample of cycle `cycle` (samples are consecutive cycles), or -1.
inline long index_of_cycle(const std::vector<CycleSample>& s, long long cycle) {
  if (s.empty()) return -1;
  const long long i = cycle - s.front().cycle;
  return i >= 0 && i < static_cast<long long>(s.size()) ? static_cast<long>(i) : -1;
}

/// A trace written as the runner goes: a header, whole rows only, timestamps increasing in
/// steps of 2 ms (one larger gap allowed where packages were lost), ending at or after
/// `until_s`. Returns the table.
inline trace::CsvTable expect_intact_trace(const std::string& path, double until_s,
                                           bool allow_one_gap) {
  const trace::CsvTable t = trace::read_csv(path);
  EXPECT_EQ(t.dropped_rows, 0) << path << " has torn or malformed rows";
  EXPECT_GT(t.rows.size(), 100u) << path;
  if (t.rows.empty()) return t;
  const std::size_t ts = t.column("timestamp_s");
  int gaps = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    const double step = std::stod(t.rows[i][ts]) - std::stod(t.rows[i - 1][ts]);
    EXPECT_GT(step, 0.001) << path << " row " << i;
    if (step > 0.003) ++gaps;
  }
  EXPECT_LE(gaps, allow_one_gap ? 1 : 0) << path << ": timestamp gaps";
  EXPECT_GE(std::stod(t.rows.back()[ts]) + 1e-9, until_s) << path << " ends early";
  return t;
}

}  // namespace wabench::harness::test
