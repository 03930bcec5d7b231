include(GoogleTest)

# One test binary per library; gtest_discover_tests registers each case with CTest, labelled
# "unit" (fast, run again under the sanitizers) unless LABEL names another (e.g. "physics").
function(wabench_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main wabench_warnings)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${ARG_LABEL})
endfunction()

add_subdirectory(support)
add_subdirectory(controller)
add_subdirectory(robot)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/harness/CMakeLists.txt)
  add_subdirectory(harness)
endif()
add_subdirectory(harness_results)
add_subdirectory(harness_trial)
add_subdirectory(harness_sweep)
if(WABENCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

add_subdirectory(harness_world)
add_subdirectory(harness_virtual_robot)
