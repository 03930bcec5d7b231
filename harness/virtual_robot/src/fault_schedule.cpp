#include "harness/virtual_robot/fault_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace wabench::harness {
namespace {

[[noreturn]] void bad(const std::string& spec, const std::string& why) {
  throw std::invalid_argument("--fault '" + spec + "': " + why +
                              " (expected protective_stop@T, drop:N@T, delay:MS[:N]@T or "
                              "disconnect@T, T seconds after the program started)");
}

double parse_double(const std::string& spec, const std::string& text, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v) || v < 0.0)
    bad(spec, std::string(what) + " '" + text + "' is not a number >= 0");
  return v;
}

int parse_count(const std::string& spec, const std::string& text, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end == nullptr || *end != '\0' || v < 1 || v > 1000000)
    bad(spec, std::string(what) + " '" + text + "' is not an integer 1-1000000");
  return static_cast<int>(v);
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t at = text.find(sep, begin);
    parts.push_back(text.substr(begin, at - begin));
    if (at == std::string::npos) return parts;
    begin = at + 1;
  }
}

}  // namespace

ScheduledFault parse_fault(const std::string& spec) {
  const std::size_t at = spec.rfind('@');
  if (at == std::string::npos) bad(spec, "no '@T'");
  ScheduledFault f;
  f.spec = spec;
  f.after_program_start_s = parse_double(spec, spec.substr(at + 1), "time");
  const std::vector<std::string> parts = split(spec.substr(0, at), ':');
  const std::string& kind = parts[0];
  if (kind == "protective_stop" && parts.size() == 1) {
    f.kind = FaultKind::kProtectiveStop;
  } else if (kind == "disconnect" && parts.size() == 1) {
    f.kind = FaultKind::kDisconnect;
  } else if (kind == "drop" && parts.size() == 2) {
    f.kind = FaultKind::kDropPackages;
    f.count = parse_count(spec, parts[1], "package count");
  } else if (kind == "delay" && (parts.size() == 2 || parts.size() == 3)) {
    f.kind = FaultKind::kDelayPackages;
    f.delay = std::chrono::milliseconds(parse_count(spec, parts[1], "delay [ms]"));
    f.count = parts.size() == 3 ? parse_count(spec, parts[2], "package count") : 1;
  } else {
    bad(spec, "unknown fault '" + spec.substr(0, at) + "'");
  }
  return f;
}

FaultSchedule::FaultSchedule(std::vector<ScheduledFault> faults) : faults_(std::move(faults)) {
  std::stable_sort(faults_.begin(), faults_.end(),
                   [](const ScheduledFault& a, const ScheduledFault& b) {
                     return a.after_program_start_s < b.after_program_start_s;
                   });
}

void FaultSchedule::on_cycle(const CycleRecord& record, VirtualUr5eServer& server,
                             const std::function<void(const std::string&)>& log) {
  if (program_start_s_ < 0.0) {
    if (record.program != ProgramStatus::kRunning) return;
    program_start_s_ = record.timestamp_s;
  }
  // Half a cycle of slack: timestamps are multiples of 2 ms up to rounding.
  const double since = record.timestamp_s - program_start_s_ + 0.5 * kCyclePeriod_s;
  while (fired_ < faults_.size() && faults_[fired_].after_program_start_s <= since) {
    const ScheduledFault& f = faults_[fired_++];
    switch (f.kind) {
      case FaultKind::kProtectiveStop:
        server.protective_stop();
        break;
      case FaultKind::kDropPackages:
        server.drop_next_packages(f.count);
        break;
      case FaultKind::kDelayPackages:
        server.delay_next_packages(f.delay, f.count);
        break;
      case FaultKind::kDisconnect:
        server.disconnect_clients();
        break;
    }
    if (log)
      log("fault " + f.spec + " injected at robot time " + std::to_string(record.timestamp_s) +
          " s (" + std::to_string(record.timestamp_s - program_start_s_) +
          " s after the program started)");
  }
}

}  // namespace wabench::harness
