add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE controller rigid_plant benchmark::benchmark
                      wabench_warnings)
