#include "robot/config/tool_identification.hpp"

namespace wabench::config {
namespace {
nlohmann::json vec(const controller::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
}  // namespace

nlohmann::json tool_snippet(const controller::ToolEstimate& e,
                            const controller::ToolIdentificationParams& p) {
  nlohmann::json j;
  j["controller"]["tool"] = {{"mass_kg", e.mass_kg}, {"com_sensor_m", vec(e.com_sensor_m)}};
  j["identified"] = {{"mass_std_kg", e.mass_std_kg},
                     {"com_std_sensor_m", vec(e.com_std_sensor_m)},
                     {"force_residual_rms_N", e.force_residual_rms_N},
                     {"torque_residual_rms_Nm", e.torque_residual_rms_Nm},
                     {"samples", e.samples},
                     {"excitation_rms_m_per_s2", e.excitation_rms_m_per_s2},
                     {"window_s", p.window_s},
                     {"lift_m", p.lift_m},
                     {"blocks", p.blocks}};
  return j;
}

}  // namespace wabench::config
