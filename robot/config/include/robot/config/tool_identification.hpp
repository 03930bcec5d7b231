#pragma once
/// The tool identification's command-line options and its result as JSON, shared by `wabench
/// identify-tool` (simulated) and `ur5e_rtde_runner --identify-tool` (the robot).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "controller/tool_identification.hpp"

namespace wabench::config {

/// --id-window-s, --id-lift-m, --id-lift-s, --id-blocks, range-checked (ToolIdentificationParams
/// validates the rest when the identifier is built).
inline void add_tool_id_options(CLI::App& app, controller::ToolIdentificationParams& p) {
  app.add_option("--id-window-s", p.window_s, "tool identification: excitation window [s]")
      ->check(CLI::Range(2.0, 120.0));
  app.add_option("--id-lift-m", p.lift_m, "tool identification: lift before the window [m]")
      ->check(CLI::Range(0.0, 0.3));
  app.add_option("--id-lift-s", p.lift_s, "tool identification: the lift's duration [s]")
      ->check(CLI::Range(0.5, 20.0));
  app.add_option("--id-blocks", p.blocks, "tool identification: jackknife blocks")
      ->check(CLI::Range(4, 64));
}

/// {"controller": {"tool": {"mass_kg", "com_sensor_m"}}} to paste into a config, and
/// "identified": the stds, the residuals, the samples and the identification's parameters.
nlohmann::json tool_snippet(const controller::ToolEstimate& e,
                            const controller::ToolIdentificationParams& p);

}  // namespace wabench::config
