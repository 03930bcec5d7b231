# Recorded runs on the shipped scenarios' simulated run folders (metrics, replay, twin rows).
wabench_add_test(test_recorded_runs test_recorded_runs.cpp LABEL e2e
                 FIXTURES_REQUIRED scenario_runs)
target_link_libraries(test_recorded_runs PRIVATE hardware)
target_compile_definitions(test_recorded_runs PRIVATE
                           WABENCH_SCENARIOS_DIR="${CMAKE_BINARY_DIR}/scenarios")
