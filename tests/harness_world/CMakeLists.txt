# The Bullet world: oracle tests against the analytic static wrench, speedl tracking; benchmark.
wabench_add_test(test_bullet_world test_bullet_world.cpp LABEL physics)
find_package(Threads REQUIRED)
target_link_libraries(test_bullet_world PRIVATE bullet_world Threads::Threads)
# The analytic grasp-friction model is the oracle of the stick threshold.
target_link_libraries(test_bullet_world PRIVATE analysis)
target_compile_definitions(test_bullet_world PRIVATE WABENCH_HAVE_GRASP_ANALYSIS=1)

add_executable(bench_world bench_world.cpp)
target_link_libraries(bench_world PRIVATE bullet_world wabench_warnings)
