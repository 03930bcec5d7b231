wabench_add_test(test_trial_metrics test_metrics.cpp)
target_link_libraries(test_trial_metrics PRIVATE trial_metrics rigid_plant)
target_compile_definitions(test_trial_metrics PRIVATE WABENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/results")
wabench_add_test(test_grasp_tare test_grasp_tare.cpp LABEL physics)
target_link_libraries(test_grasp_tare PRIVATE trial trace)
target_compile_definitions(test_grasp_tare PRIVATE
                           WABENCH_SWEEPS_DIR="${PROJECT_SOURCE_DIR}/sweeps")
wabench_add_test(test_tool_identification_sim test_tool_identification.cpp LABEL physics)
target_link_libraries(test_tool_identification_sim PRIVATE trial robot_config)
target_compile_definitions(test_tool_identification_sim PRIVATE
                           WABENCH_SWEEPS_DIR="${PROJECT_SOURCE_DIR}/sweeps")
wabench_add_test(test_trial_config test_trial_config.cpp)
target_link_libraries(test_trial_config PRIVATE trial config_test_support)

# The shipped scenarios run end to end (so they cannot rot): each writes a run folder.
foreach(scenario paper_representative paper_nominal paper_stacking compensation_off)
  add_test(NAME scenario_${scenario}
           COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/scenarios/${scenario}' && '$<TARGET_FILE:wabench>' run '${PROJECT_SOURCE_DIR}/sweeps/${scenario}.json' --out '${CMAKE_BINARY_DIR}/scenarios/${scenario}' && test -s '${CMAKE_BINARY_DIR}/scenarios/${scenario}/trace.csv'")
  set_tests_properties(scenario_${scenario} PROPERTIES LABELS e2e PASS_REGULAR_EXPRESSION "1 trials run"
                       FIXTURES_SETUP "scenario_run_${scenario};scenario_runs")
endforeach()
add_test(NAME sweep_quick
         COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/scenarios/quick' && '$<TARGET_FILE:wabench>' sweep '${PROJECT_SOURCE_DIR}/sweeps/quick.json' --out '${CMAKE_BINARY_DIR}/scenarios/quick'")
set_tests_properties(sweep_quick PROPERTIES LABELS e2e PASS_REGULAR_EXPRESSION "8 trials run"
                     FIXTURES_SETUP sweep_quick_run)
# A bad config is an error naming the key, exit code 2, before anything runs.
add_test(NAME wabench_bad_config
         COMMAND sh -c "echo '{\"scene\": {\"bar_widht_m\": 0.02}}' > '${CMAKE_BINARY_DIR}/bad_config.json'; '$<TARGET_FILE:wabench>' run '${CMAKE_BINARY_DIR}/bad_config.json' --out '${CMAKE_BINARY_DIR}/scenarios/bad'; test $? -eq 2")
set_tests_properties(wabench_bad_config PROPERTIES LABELS e2e)

# The paper's acceptance: the four scenarios at seeds 1-10 (sweeps/acceptance), then every row
# checked against its criterion.
foreach(scenario paper_representative paper_nominal paper_stacking compensation_off com_calibration
                slip joint)
  add_test(NAME acceptance_run_${scenario}
           COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/acceptance/${scenario}' && '$<TARGET_FILE:wabench>' sweep '${PROJECT_SOURCE_DIR}/sweeps/acceptance/${scenario}.json' --out '${CMAKE_BINARY_DIR}/acceptance/${scenario}' --threads 1 --quiet")
  set_tests_properties(acceptance_run_${scenario} PROPERTIES LABELS e2e
                       PASS_REGULAR_EXPRESSION "[1348]0 trials run" FIXTURES_SETUP acceptance_runs)
endforeach()
wabench_add_test(test_acceptance test_acceptance.cpp LABEL e2e FIXTURES_REQUIRED acceptance_runs)
target_link_libraries(test_acceptance PRIVATE trace nlohmann_json::nlohmann_json)
target_compile_definitions(test_acceptance PRIVATE
                           WABENCH_ACCEPTANCE_DIR="${CMAKE_BINARY_DIR}/acceptance")

# wabench compare on the acceptance folders: the nominal placement regresses the correction
# error (exit 1), a run against itself does not (exit 0), an unknown metric is bad input (2).
set(acceptance ${CMAKE_BINARY_DIR}/acceptance)
set(wabench_compare "'$<TARGET_FILE:wabench>' compare '${acceptance}/paper_representative'")
# Each checks the exit code and the message (output captured, echoed, then grepped).
add_test(NAME compare_detects_regression
         COMMAND sh -c "out=$(${wabench_compare} '${acceptance}/paper_nominal' --metric correction_command_error_m --fail-if correction_command_error_m:0.001 2>&1); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q 'regression: correction_command_error_m'")
add_test(NAME compare_same_run_passes
         COMMAND sh -c "out=$(${wabench_compare} '${acceptance}/paper_representative' --json --fail-if correction_command_error_m:0 --fail-if balanced:-0.01 2>&1); rc=$?; echo \"$out\"; test $rc -eq 0 && echo \"$out\" | grep -q '\"regressed\": false'")
add_test(NAME compare_unknown_metric_exits_2
         COMMAND sh -c "out=$(${wabench_compare} '${acceptance}/paper_nominal' --metric no_such_metric 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q no_such_metric")
set_tests_properties(compare_detects_regression compare_same_run_passes
                     compare_unknown_metric_exits_2
                     PROPERTIES LABELS e2e FIXTURES_REQUIRED acceptance_runs)

# The bench command runs and reports (its figures are measured by hand, not asserted).
add_test(NAME bench_command_reports
         COMMAND sh -c "'$<TARGET_FILE:wabench>' bench '${PROJECT_SOURCE_DIR}/sweeps/paper_representative.json' --trials 1 --repetitions 1 --threads 1")
set_tests_properties(bench_command_reports PROPERTIES LABELS e2e
                     PASS_REGULAR_EXPRESSION "threads 1: [0-9.]+ trials/s .*1000 trials in")
add_test(NAME bench_phases_reports
         COMMAND sh -c "'$<TARGET_FILE:wabench>' bench '${PROJECT_SOURCE_DIR}/sweeps/paper_representative.json' --phases --trials 1")
set_tests_properties(bench_phases_reports PROPERTIES LABELS e2e
                     PASS_REGULAR_EXPRESSION "pre_place .*%.*\n.*settling .*\n  total +[0-9.]+ +100.0 %")
add_test(NAME bench_traced_reports
         COMMAND sh -c "'$<TARGET_FILE:wabench>' bench '${PROJECT_SOURCE_DIR}/sweeps/paper_representative.json' --trials 1 --repetitions 1 --threads 1 --traced")
set_tests_properties(bench_traced_reports PROPERTIES LABELS e2e
                     PASS_REGULAR_EXPRESSION "traced: a trial writing its trace takes [0-9.]+x an untraced one")
