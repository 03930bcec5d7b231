wabench_add_test(test_sweep test_sweep_spec.cpp test_sweep_runner.cpp test_compare.cpp)
target_link_libraries(test_sweep PRIVATE sweep robot_config trial_metrics rigid_plant)

# Resume after a real SIGKILL at several moments, against an uninterrupted run of the same sweep.
add_test(NAME sweep_sigkill_resume
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sigkill_resume.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR}/sweeps/quick.json ${CMAKE_BINARY_DIR}/sigkill_resume)
set_tests_properties(sweep_sigkill_resume PROPERTIES LABELS e2e RUN_SERIAL TRUE)
