add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE controller rigid_plant benchmark::benchmark
                      wabench_warnings)

# The runner against the virtual UR5e on loopback, in real time (a measurement, not a test).
add_executable(bench_rtde_loop bench_rtde_loop.cpp)
target_link_libraries(bench_rtde_loop PRIVATE virtual_robot_bullet runner CLI11::CLI11
                      wabench_warnings)
target_compile_definitions(bench_rtde_loop PRIVATE WABENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_trace bench_trace.cpp)
target_link_libraries(bench_trace PRIVATE controller rigid_plant trace benchmark::benchmark
                      wabench_warnings)
