# Monte Carlo sweeps: axes over config paths, trial planning, running, resume, shards, merge,
# comparing two runs.
add_library(sweep STATIC src/json_path.cpp src/sweep_spec.cpp src/sweep_runner.cpp src/compare.cpp)
target_include_directories(sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sweep PUBLIC nlohmann_json::nlohmann_json robot_config results
                      PRIVATE trace OpenMP::OpenMP_CXX wabench_warnings)
