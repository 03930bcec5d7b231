# Every bad input to wabench and the UR5e runner exits 2 naming it (one table, one row each).
add_test(NAME cli_bad_inputs_exit_2
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:wabench>
                 $<TARGET_FILE:ur5e_rtde_runner> ${PROJECT_SOURCE_DIR}/sweeps
                 ${CMAKE_BINARY_DIR}/cli_bad_inputs)
set_tests_properties(cli_bad_inputs_exit_2 PROPERTIES LABELS e2e)
# Peak memory of metrics, replay and twin on a 1-minute and a 10-minute run (the representative
# scenario's trace repeated): within 1.2x, however long the trace.
# WABENCH_PYTHON3: found in tests/tools.
add_test(NAME trace_memory_flat
         COMMAND ${WABENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/trace_memory.py
                 $<TARGET_FILE:wabench> ${CMAKE_BINARY_DIR}/scenarios/paper_representative
                 ${CMAKE_BINARY_DIR}/trace_memory)
set_tests_properties(trace_memory_flat PROPERTIES LABELS e2e
                     FIXTURES_REQUIRED scenario_run_paper_representative)
