# The closed-loop trial: its config, metrics and runner.
add_library(trial_metrics STATIC src/metrics.cpp)
target_include_directories(trial_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trial_metrics PUBLIC controller trace PRIVATE wabench_warnings)


add_library(trial STATIC src/trial_config.cpp src/simulated_ur5e.cpp src/trial.cpp)
target_link_libraries(trial PUBLIC trial_metrics bullet_world sensor_model robot_config
                      PRIVATE wabench_warnings)

