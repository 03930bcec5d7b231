# Recorded runs on the shipped scenarios' simulated run folders (metrics, replay, twin rows).
wabench_add_test(test_recorded_runs test_recorded_runs.cpp LABEL e2e
                 FIXTURES_REQUIRED scenario_runs)
target_link_libraries(test_recorded_runs PRIVATE hardware)
target_compile_definitions(test_recorded_runs PRIVATE
                           WABENCH_SCENARIOS_DIR="${CMAKE_BINARY_DIR}/scenarios")
# The trial config's JSON Schema against the field reader (the runner checks the committed copy).
wabench_add_test(test_config_schema test_config_schema.cpp)
target_link_libraries(test_config_schema PRIVATE hardware robot_config config_test_support)
target_compile_definitions(test_config_schema PRIVATE
                           WABENCH_SWEEPS_DIR="${PROJECT_SOURCE_DIR}/sweeps")
