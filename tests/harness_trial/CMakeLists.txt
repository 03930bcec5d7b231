wabench_add_test(test_trial_metrics test_metrics.cpp)
target_link_libraries(test_trial_metrics PRIVATE trial_metrics rigid_plant)

# The shipped scenarios run end to end (so they cannot rot): each writes a run folder.
foreach(scenario paper_representative paper_nominal paper_stacking compensation_off)
  add_test(NAME scenario_${scenario}
           COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/scenarios/${scenario}' && '$<TARGET_FILE:wabench>' run '${PROJECT_SOURCE_DIR}/sweeps/${scenario}.json' --out '${CMAKE_BINARY_DIR}/scenarios/${scenario}' && test -s '${CMAKE_BINARY_DIR}/scenarios/${scenario}/trace.csv'")
  set_tests_properties(scenario_${scenario} PROPERTIES LABELS e2e PASS_REGULAR_EXPRESSION "1 trials run")
endforeach()
add_test(NAME sweep_quick
         COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/scenarios/quick' && '$<TARGET_FILE:wabench>' sweep '${PROJECT_SOURCE_DIR}/sweeps/quick.json' --out '${CMAKE_BINARY_DIR}/scenarios/quick'")
set_tests_properties(sweep_quick PROPERTIES LABELS e2e PASS_REGULAR_EXPRESSION "8 trials run")
# A bad config is an error naming the key, exit code 2, before anything runs.
add_test(NAME wabench_bad_config
         COMMAND sh -c "echo '{\"scene\": {\"bar_widht_m\": 0.02}}' > '${CMAKE_BINARY_DIR}/bad_config.json'; '$<TARGET_FILE:wabench>' run '${CMAKE_BINARY_DIR}/bad_config.json' --out '${CMAKE_BINARY_DIR}/scenarios/bad'; test $? -eq 2")
set_tests_properties(wabench_bad_config PROPERTIES LABELS e2e)
