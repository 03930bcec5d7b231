include(GoogleTest)

# One test binary per library; gtest_discover_tests registers each case with CTest, labelled
# "unit" (fast, run again under the sanitizers) unless LABEL names another (e.g. "physics").
# SERIAL: the cases run alone (RUN_SERIAL), for real-time tests a parallel test could starve.
function(wabench_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "LABEL;FIXTURES_REQUIRED" "" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  if(ARG_LABEL STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY WABENCH_UNIT_TESTS ${name})
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main wabench_warnings)
  set(props LABELS ${ARG_LABEL})
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  if(ARG_FIXTURES_REQUIRED)
    list(APPEND props FIXTURES_REQUIRED ${ARG_FIXTURES_REQUIRED})
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(support)
add_subdirectory(controller)
add_subdirectory(robot)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/harness/CMakeLists.txt)
  add_subdirectory(harness)
endif()
add_subdirectory(harness_results)
add_subdirectory(harness_trial)
add_subdirectory(harness_hardware)
add_subdirectory(harness_sweep)
add_subdirectory(harness_noise)
add_subdirectory(cluster)
if(WABENCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

add_subdirectory(harness_world)
add_subdirectory(harness_virtual_robot)
add_subdirectory(tools)
add_subdirectory(cli)

# `unit_tests` builds every program labelled unit, so the sanitizer stage of .ci/run runs them
# all without a list of its own.
get_property(wabench_unit_tests GLOBAL PROPERTY WABENCH_UNIT_TESTS)
add_custom_target(unit_tests)
add_dependencies(unit_tests ${wabench_unit_tests})

# `sanitized_tests`: what the sanitizer stage runs beyond the unit tests - the tools (wabench, the
# runner) and the recorded-run and runner test programs.
add_custom_target(sanitized_tests)
add_dependencies(sanitized_tests wabench ur5e_rtde_runner test_recorded_runs test_runner_e2e
                 test_runner_faults)
