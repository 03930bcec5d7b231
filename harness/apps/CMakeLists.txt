# The controller on the physics-free plant, no simulation.
add_executable(controller_demo controller_demo.cpp)
target_link_libraries(controller_demo PRIVATE rigid_plant robot_config CLI11::CLI11 wabench_warnings)

# The wabench command line: main and the table of subcommands (wabench.cpp), one file per group
# of subcommands.
add_executable(wabench
  wabench.cpp
  trial_sweep.cpp
  commands_sweep.cpp
  commands_bench.cpp
  commands_recorded.cpp
  commands_tool.cpp
  commands_schema.cpp
  # `wabench serve`: the virtual UR5e over the Bullet simulation.
  wabench_serve.cpp)
target_link_libraries(wabench PRIVATE trial sweep sensor_noise hardware CLI11::CLI11 wabench_warnings)
target_link_libraries(wabench PRIVATE virtual_robot_bullet)
