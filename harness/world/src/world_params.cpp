// WorldParams' defaults and the checks of its fields that a field rule cannot state alone.
#include "harness/world/world_params.hpp"

#include <cmath>
#include <string>

#include "controller/number_text.hpp"

namespace wabench::harness {
namespace {

using controller::number_text;

// A derived limit (0.45 x 0.04 = 0.018000000000000002) to 6 significant digits.
std::string rounded_text(double v) {
  return controller::number_text_significant(v, 6);
}

void require(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) fields::reject("scene." + field, value, expected);
}

}  // namespace

WorldParams WorldParams::defaults() {
  WorldParams p;
  p.urdf_path = std::string(WABENCH_URDF_DIR) + "/ur5e_2f140.urdf";
  return p;
}

void WorldParams::validate() const {
  fields::validate_fields(*this, "scene");
  // Fields that are not config keys, and checks relating fields.
  if (urdf_path.empty()) fields::reject("scene.urdf_path", "\"\"", "the arm's URDF file");
  require(std::isfinite(control_period_s) && control_period_s >= physics_dt_s, "control_period_s",
          control_period_s,
          "a period >= physics_dt_s (control_period_s is controller.safety.nominal_period_s)");
  const double ratio = control_period_s / physics_dt_s;
  require(std::abs(ratio - std::round(ratio)) < 1e-9, "physics_dt_s", physics_dt_s,
          "a step dividing control_period_s (controller.safety.nominal_period_s = " +
              number_text(control_period_s) + ") into whole steps");
  require(
      std::isfinite(servo_position_gain) && servo_position_gain > 0.0 && servo_position_gain <= 1.0,
      "servo_position_gain", servo_position_gain, "(0, 1]");
  require(!bar_enabled || bar_top_z_m > table_top_z_m, "bar_top_z_m", bar_top_z_m,
          "above scene.table_top_z_m = " + number_text(table_top_z_m));
  for (int i = 0; i < 3; ++i) {
    const double limit = 0.45 * payload.size_m[i];
    require(std::abs(payload.com_offset_block_m[i]) <= limit,
            "payload.com_offset_block_m[" + std::to_string(i) + "]", payload.com_offset_block_m[i],
            "within 90 % of the half extent: |value| <= " + rounded_text(limit) + " m");
  }
  require(std::abs(payload.grasp_point_m) <= 0.5 * payload.size_m.x(), "payload.grasp_point_m",
          payload.grasp_point_m,
          "on the block: |value| <= " + rounded_text(0.5 * payload.size_m.x()) + " m");
  if (!gripper_enabled && payload.start == PayloadStart::kInGripper)
    fields::reject("scene.payload.start", "\"in_gripper\"", "a payload start without the gripper");
}

}  // namespace wabench::harness
