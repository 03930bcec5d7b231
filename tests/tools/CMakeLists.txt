# The plotting scripts (tools/) on the run folders the harness_trial e2e tests write.
# /usr/bin/python3 first: the Debian matplotlib and numpy live there, not in a pyenv on PATH.
find_program(WABENCH_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "Python 3 with matplotlib and numpy, for tools/plot_*.py")
find_program(WABENCH_PYTHON3 NAMES python3)
if(NOT WABENCH_PYTHON3)
  message(STATUS "tests/tools: no python3 found, plot tests not registered")
  return()
endif()
# The size rules of the product code (tools/code_sizes.py, libclang from python3-clang-14) over
# this build's compile_commands.json; alone, since it keeps both cores busy for a minute and the
# real-time tests beside it would see stalls.
add_test(NAME code_sizes COMMAND ${WABENCH_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/code_sizes.py
                                 ${CMAKE_BINARY_DIR})
set_tests_properties(code_sizes PROPERTIES LABELS structure RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION
                     "every size rule holds")

execute_process(COMMAND ${WABENCH_PYTHON3} -c "import matplotlib, numpy"
                RESULT_VARIABLE wabench_plot_deps OUTPUT_QUIET ERROR_QUIET)
if(NOT wabench_plot_deps EQUAL 0)
  message(STATUS "tests/tools: ${WABENCH_PYTHON3} lacks matplotlib or numpy "
                 "(apt-get install python3-matplotlib python3-numpy), plot tests not registered")
  return()
endif()

set(scenarios ${CMAKE_BINARY_DIR}/scenarios)
foreach(scenario paper_representative paper_nominal paper_stacking compensation_off)
  set(pngs com_estimate.png tcp_tracking.png placement.png)
  if(scenario STREQUAL "paper_stacking")
    list(APPEND pngs stacking.png)
  endif()
  add_test(NAME plot_trial_${scenario}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plot_trial_test.sh ${WABENCH_PYTHON3}
                   ${PROJECT_SOURCE_DIR}/tools/plot_trial.py ${scenarios}/${scenario}
                   ${CMAKE_CURRENT_BINARY_DIR}/plot_trial_${scenario} ${pngs})
  set_tests_properties(plot_trial_${scenario} PROPERTIES LABELS e2e
                       FIXTURES_REQUIRED scenario_run_${scenario})
endforeach()

add_test(NAME plot_sweep_quick
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plot_sweep_test.sh ${WABENCH_PYTHON3}
                 ${PROJECT_SOURCE_DIR}/tools/plot_sweep.py ${scenarios}/quick
                 ${CMAKE_CURRENT_BINARY_DIR}/plot_sweep_quick correction_command_error_m
                 controller.placement.correction)
set_tests_properties(plot_sweep_quick PROPERTIES LABELS e2e FIXTURES_REQUIRED sweep_quick_run)

add_test(NAME plot_twin_representative
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plot_twin_test.sh ${WABENCH_PYTHON3}
                 ${PROJECT_SOURCE_DIR}/tools/plot_twin.py $<TARGET_FILE:wabench>
                 ${scenarios}/paper_representative ${CMAKE_CURRENT_BINARY_DIR}/plot_twin)
set_tests_properties(plot_twin_representative PROPERTIES LABELS e2e
                     FIXTURES_REQUIRED scenario_run_paper_representative)
