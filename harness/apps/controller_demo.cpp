// Runs the controller library through the whole task against the physics-free rigid plant and
// prints the phase timeline, the estimates against the truth, and the placement command.
// The Bullet simulation (wabench) supersedes it for trials; this shows the library alone.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "controller/controller.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"
#include "robot/config/controller_config.hpp"

namespace ctl = wabench::controller;

int main(int argc, char** argv) {
  CLI::App app{"Controller demo: the full pick-and-place task against a rigid-body plant"};
  std::string config_path;
  wabench::harness::RigidPlantParams plant;
  double r_x_mm = -85.0;
  double r_y_mm = 0.0;
  double r_z_mm = -10.0;
  double max_time_s = 120.0;
  app.add_option("--config", config_path, "controller parameters (JSON); defaults if omitted")
      ->check(CLI::ExistingFile);
  app.add_option("--mass", plant.payload_mass_kg, "payload mass [kg]")
      ->check(CLI::Range(0.05, 5.0));
  app.add_option("--com-x-mm", r_x_mm, "payload CoM x from the TCP [mm]");
  app.add_option("--com-y-mm", r_y_mm, "payload CoM y from the TCP [mm]");
  app.add_option("--com-z-mm", r_z_mm, "payload CoM z from the TCP [mm]");
  app.add_option("--force-noise", plant.force_noise_std_N, "white force noise sigma [N]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--torque-noise", plant.torque_noise_std_Nm, "white torque noise sigma [N m]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", plant.seed, "noise seed");
  bool dump_config = false;
  app.add_flag("--dump-config", dump_config, "print the resolved controller parameters and exit");
  CLI11_PARSE(app, argc, argv);
  plant.payload_com_from_tcp_base_m = ctl::Vec3(r_x_mm, r_y_mm, r_z_mm) * 1e-3;

  ctl::ControllerParams params;
  try {
    if (!config_path.empty())
      params = wabench::config::controller_params_from_json(
          wabench::config::read_json_file(config_path));
    if (dump_config) {
      std::cout << wabench::config::to_json(params).dump(2) << "\n";
      return 0;
    }
    params.tool.mass_kg = plant.tool_mass_kg;
    params.tool.com_sensor_m = plant.tool_com_sensor_m;
    params.tool.tcp_offset_m = plant.tcp_offset_m;
    plant.start_tcp_base_m = params.task.waypoints.start_m;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  ctl::WrenchAwareController controller(params);
  wabench::harness::RigidPlant world(plant);
  ctl::ControllerOutput out;
  const double dt = params.safety.nominal_period_s;
  ctl::Phase last = ctl::Phase::kFault;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  long steps = 0;
  double place_tcp_x = 0.0, place_tcp_y = 0.0;
  std::printf("%8s  %-15s  %s\n", "t [s]", "phase", "TCP [mm]");
  for (double t = 0.0; t < max_time_s && status == ctl::StepStatus::kOk; t += dt) {
    const auto& in = world.sense();
    status = controller.step(in, dt, out);
    ++steps;
    if (out.diag.phase != last) {
      const ctl::Vec3 p = world.tcp_position() * 1e3;
      std::printf("%8.3f  %-15s  (%7.1f, %7.1f, %7.1f)\n", t, ctl::phase_name(out.diag.phase),
                  p.x(), p.y(), p.z());
      if (out.diag.phase == ctl::Phase::kRelease) {
        place_tcp_x = p.x();
        place_tcp_y = p.y();
      }
      last = out.diag.phase;
    }
    world.apply(out, dt);
  }
  const auto& d = out.diag;
  const ctl::Vec3 r = plant.payload_com_from_tcp_base_m * 1e3;
  std::printf("\nstatus %s%s%s, %ld steps (%.1f s of task time)\n",
              status == ctl::StepStatus::kDone ? "done" : "fault", d.faults ? " faults=" : "",
              ctl::describe_faults(d.faults).c_str(), steps, static_cast<double>(steps) * dt);
  std::printf("warnings: %s\n", d.warnings ? ctl::describe_warnings(d.warnings).c_str() : "none");
  std::printf("mass      true %.4f kg   estimate %.4f kg (spread %.4f, %d samples)\n",
              plant.payload_mass_kg, d.mass.mass_kg, d.mass.spread_kg, d.mass.samples);
  std::printf("CoM r     true (%.2f, %.2f, %.2f) mm   estimate (%.2f, %.2f, %.2f) mm\n", r.x(),
              r.y(), r.z(), d.com.used_m.x() * 1e3, d.com.used_m.y() * 1e3, d.com.used_m.z() * 1e3);
  std::printf("CoM std   (%.3f, %.3f, %.3f) mm, rank %d, condition %.1f, %d samples\n",
              d.com.std_m.x() * 1e3, d.com.std_m.y() * 1e3, d.com.std_m.z() * 1e3, d.com.rank,
              d.com.condition_number, d.com.samples);
  std::printf("place cmd (%.2f, %.2f) mm, TCP at release (%.2f, %.2f) mm\n",
              d.placement.place_cmd_base.x() * 1e3, d.placement.place_cmd_base.y() * 1e3,
              place_tcp_x, place_tcp_y);
  return status == ctl::StepStatus::kDone ? 0 : 1;
}
