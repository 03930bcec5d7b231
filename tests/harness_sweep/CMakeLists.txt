wabench_add_test(test_sweep test_sweep_spec.cpp test_sweep_runner.cpp test_compare.cpp
                 test_sweep_trial_paths.cpp)
target_link_libraries(test_sweep PRIVATE sweep robot_config trial trial_metrics rigid_plant)

# Resume after a real SIGKILL at several moments, against an uninterrupted run of the same sweep.
add_test(NAME sweep_sigkill_resume
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sigkill_resume.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR}/sweeps/quick.json ${CMAKE_BINARY_DIR}/sigkill_resume)
set_tests_properties(sweep_sigkill_resume PROPERTIES LABELS e2e RUN_SERIAL TRUE)

# SIGTERM / SIGINT stop a sweep between trials with 143 / 130, whole rows kept, and it resumes.
add_test(NAME sweep_sigterm_resume
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sigterm_resume.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR}/sweeps/quick.json ${CMAKE_BINARY_DIR}/sigterm_resume)
set_tests_properties(sweep_sigterm_resume PROPERTIES LABELS e2e RUN_SERIAL TRUE)

# One writer per run folder: a --resume while the sweep still runs is refused naming its pid.
add_test(NAME sweep_two_writers_one_folder
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/two_writers.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR}/sweeps/quick.json ${CMAKE_BINARY_DIR}/two_writers)
set_tests_properties(sweep_two_writers_one_folder PROPERTIES LABELS e2e)

# Progress (done/total, trials/s, ETA) goes to a terminal, and not to a pipe or file.
add_test(NAME sweep_progress_on_a_terminal
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/progress_tty.sh $<TARGET_FILE:wabench>
                 ${PROJECT_SOURCE_DIR}/sweeps/quick.json ${CMAKE_BINARY_DIR}/progress_tty)
add_test(NAME sweep_progress_quiet_off_a_terminal
         COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/progress_file' && '$<TARGET_FILE:wabench>' sweep '${PROJECT_SOURCE_DIR}/sweeps/quick.json' --out '${CMAKE_BINARY_DIR}/progress_file' --trials 1 --quiet 2> '${CMAKE_BINARY_DIR}/progress_file.err' && ! grep -q ETA '${CMAKE_BINARY_DIR}/progress_file.err'")
set_tests_properties(sweep_progress_on_a_terminal sweep_progress_quiet_off_a_terminal
                     PROPERTIES LABELS e2e)
