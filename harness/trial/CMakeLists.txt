# The closed-loop trial: metrics (and, with the world, the runner).
add_library(trial_metrics STATIC src/metrics.cpp)
target_include_directories(trial_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trial_metrics PUBLIC controller trace PRIVATE wabench_warnings)
