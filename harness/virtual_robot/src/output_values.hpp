#pragma once
/// The values of the virtual UR5e's output fields in one cycle: what each OutputSource reports.
/// Private to the virtual_robot library (the server's cycle fills its clients' packages).

#include <cstdint>

#include "harness/virtual_robot/robot_backend.hpp"
#include "harness/virtual_robot/rtde_fields.hpp"
#include "robot/rtde/field_type.hpp"
#include "robot/rtde/ur_status.hpp"

namespace wabench::harness {

/// Everything an output field can report in one cycle; the pointers live for the cycle.
struct Frame {
  double timestamp_s = 0.0;
  const RobotSnapshot* snapshot = nullptr;
  const RegisterBank* outputs = nullptr;
  const RegisterBank* inputs = nullptr;
  std::int32_t safety_mode = rtde::code(rtde::SafetyMode::kNormal);
  std::uint32_t runtime_state = rtde::code(rtde::RuntimeState::kStopped);
  std::uint32_t robot_status_bits = 0;
  std::uint32_t safety_status_bits = 0;
  double execution_time_s = 0.0;
};

/// Writes the field's current value into `v` (already of the field's type: no allocation).
void fill_value(const OutputField& f, const Frame& fr, rtde::Value& v);

}  // namespace wabench::harness
