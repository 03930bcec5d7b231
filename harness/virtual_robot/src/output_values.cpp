#include "output_values.hpp"

#include <array>

namespace wabench::harness {
namespace {

constexpr std::int32_t kRobotModeRunning = rtde::code(rtde::RobotMode::kRunning);
constexpr std::int32_t kJointRunning = 253;

std::array<double, 6> to_array(const Vec6& v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::array<double, 3> to_array(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

// Writes the field's current value into `v` (already of the field's type: no allocation).
void fill_value(const OutputField& f, const Frame& fr, rtde::Value& v) {
  const RobotSnapshot& s = *fr.snapshot;
  const auto i = static_cast<std::size_t>(f.index);
  switch (f.source) {
    case OutputSource::kZero:
      break;
    case OutputSource::kTimestamp:
      v = fr.timestamp_s;
      break;
    case OutputSource::kActualQ:
      v = to_array(s.actual_q_rad);
      break;
    case OutputSource::kActualQd:
      v = to_array(s.actual_qd_rad_per_s);
      break;
    case OutputSource::kTargetQ:
      v = to_array(s.target_q_rad);
      break;
    case OutputSource::kTargetQd:
      v = to_array(s.target_qd_rad_per_s);
      break;
    case OutputSource::kActualTcpPose:
    case OutputSource::kTargetTcpPose:
      v = to_array(s.actual_tcp_pose_base);
      break;
    case OutputSource::kActualTcpSpeed:
      v = to_array(s.actual_tcp_speed_base);
      break;
    case OutputSource::kTargetTcpSpeed:
      v = to_array(s.target_tcp_speed_base);
      break;
    case OutputSource::kActualTcpForce:
      v = to_array(s.actual_tcp_force_base);
      break;
    case OutputSource::kFtRawWrench:
      v = to_array(s.ft_raw_wrench);
      break;
    case OutputSource::kToolAccelerometer:
      v = to_array(s.tool_accelerometer_m_per_s2);
      break;
    case OutputSource::kRobotMode:
      v = kRobotModeRunning;
      break;
    case OutputSource::kJointMode:
      v = std::array<std::int32_t, 6>{kJointRunning, kJointRunning, kJointRunning,
                                      kJointRunning, kJointRunning, kJointRunning};
      break;
    case OutputSource::kSafetyMode:
    case OutputSource::kSafetyStatus:
      v = fr.safety_mode;
      break;
    case OutputSource::kRuntimeState:
      v = fr.runtime_state;
      break;
    case OutputSource::kRobotStatusBits:
      v = fr.robot_status_bits;
      break;
    case OutputSource::kSafetyStatusBits:
      v = fr.safety_status_bits;
      break;
    case OutputSource::kSpeedScaling:
      v = s.speed_scaling;
      break;
    case OutputSource::kTargetSpeedFraction:
      v = 1.0;
      break;
    case OutputSource::kActualExecutionTime:
      v = fr.execution_time_s * 1e3;  // UR reports milliseconds
      break;
    case OutputSource::kOutputIntRegister:
      v = fr.outputs->int_registers[i];
      break;
    case OutputSource::kOutputDoubleRegister:
      v = fr.outputs->double_registers[i];
      break;
    case OutputSource::kOutputBitWord:
      v = pack_bit_word(fr.outputs->bits, f.index);
      break;
    case OutputSource::kOutputBitRegister:
      v = fr.outputs->bits[i];
      break;
    case OutputSource::kInputIntRegister:
      v = fr.inputs->int_registers[i];
      break;
    case OutputSource::kInputDoubleRegister:
      v = fr.inputs->double_registers[i];
      break;
    case OutputSource::kInputBitWord:
      v = pack_bit_word(fr.inputs->bits, f.index);
      break;
    case OutputSource::kInputBitRegister:
      v = fr.inputs->bits[i];
      break;
  }
}

}  // namespace wabench::harness
