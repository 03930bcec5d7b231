# Every bad input to wabench and the UR5e runner exits 2 naming it (one table, one row each).
add_test(NAME cli_bad_inputs_exit_2
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:wabench>
                 $<TARGET_FILE:ur5e_rtde_runner> ${PROJECT_SOURCE_DIR}/sweeps
                 ${CMAKE_BINARY_DIR}/cli_bad_inputs)
set_tests_properties(cli_bad_inputs_exit_2 PROPERTIES LABELS e2e)
