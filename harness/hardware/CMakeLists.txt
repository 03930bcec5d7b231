# Recorded runs: metrics of a trace, open-loop replay through the controller library, the
# simulated twin, replay sweeps.
add_library(hardware STATIC src/trace_metrics.cpp src/replay.cpp src/twin.cpp src/robot_run.cpp
            src/config_schema.cpp)
target_include_directories(hardware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hardware PUBLIC trial sweep trace runner PRIVATE results wabench_warnings)
