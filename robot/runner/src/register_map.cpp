#include "robot/runner/register_map.hpp"

namespace wabench::runner {

std::vector<std::string> input_recipe_names() {
  std::vector<std::string> names = {"input_int_register_" + std::to_string(kCounterRegister),
                                    "input_int_register_" + std::to_string(kModeRegister),
                                    "input_int_register_" + std::to_string(kGripperCloseRegister)};
  for (int i = 0; i < 6; ++i)
    names.push_back("input_double_register_" + std::to_string(kTwistRegister0 + i));
  names.push_back("input_double_register_" + std::to_string(kAccelRegister));
  names.push_back("input_double_register_" + std::to_string(kGripForceRegister));
  names.push_back("input_double_register_" + std::to_string(kFingerSpeedRegister));
  return names;
}

std::vector<std::string> output_recipe_names() {
  return {"timestamp",
          "actual_q",
          "actual_qd",
          "actual_TCP_pose",
          "actual_TCP_speed",
          "ft_raw_wrench",
          "actual_tool_accelerometer",
          "robot_mode",
          "safety_mode",
          "runtime_state",
          "speed_scaling",
          "output_int_register_" + std::to_string(kEchoRegister),
          "output_int_register_" + std::to_string(kProgramStateRegister),
          "output_int_register_" + std::to_string(kGripperStatusRegister),
          "output_double_register_" + std::to_string(kGripperWidthRegister)};
}

}  // namespace wabench::runner
