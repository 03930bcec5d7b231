// The smallest use of the controller library: parameters, one controller, one step per cycle.
// A runner fills ControllerInput from RTDE (or a simulator from its sensor model) and sends
// out.twist_base / out.accel_m_per_s2 to speedl and out.gripper to the gripper.
#include <cstdio>

#include "controller/controller.hpp"

int main() {
  using namespace wabench::controller;
  ControllerParams params;  // the paper's defaults
  params.admittance.stiffness_N_per_m = Vec3(500.0, 500.0, 500.0);
  params.placement.layers = 2;               // stack two objects
  WrenchAwareController controller(params);  // throws std::invalid_argument if bad

  ControllerInput in;                                                 // one RTDE output package
  in.tcp_pose_base << -0.10, 0.35, 0.30, 3.14159265358979, 0.0, 0.0;  // x y z, rotation vector
  in.ft_raw_wrench << 0.0, 0.0, -11.45, 0.0, 0.0, 0.0;                // gripper weight, raw
  in.tool_accelerometer_m_per_s2 = Vec3(0.0, 0.0, -9.81);             // tool z points down

  ControllerOutput out;  // caller-owned: step() never allocates
  for (int cycle = 0; cycle < 500; ++cycle) {
    if (controller.step(in, 0.002, out) == StepStatus::kFault) {
      std::printf("fault: %s\n", describe_faults(out.diag.faults).c_str());
      return 1;
    }
  }
  std::printf("phase after 1 s: %s, speedl v = (%.3f, %.3f, %.3f) m/s\n",
              phase_name(out.diag.phase), out.twist_base[0], out.twist_base[1], out.twist_base[2]);
  return 0;
}
