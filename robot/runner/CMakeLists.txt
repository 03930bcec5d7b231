# The thin UR5e RTDE runner on the same controller library, and its register protocol.
add_library(runner STATIC src/register_map.cpp src/runner_params.cpp src/robot_program.cpp
            src/safety.cpp src/robot_link.cpp src/control_cycle.cpp src/runner.cpp
            src/realtime.cpp)
target_include_directories(runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(runner PUBLIC
                           WABENCH_URSCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../urscript")
target_link_libraries(runner PUBLIC controller robot_config rtde trace PRIVATE gripper wabench_warnings)

add_executable(ur5e_rtde_runner apps/ur5e_rtde_runner.cpp)
target_link_libraries(ur5e_rtde_runner PRIVATE runner CLI11::CLI11 wabench_warnings)
