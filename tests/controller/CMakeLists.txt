wabench_add_test(test_controller
  test_admittance.cpp
  test_com_estimator.cpp
  test_mass_and_conditioning.cpp
  test_placement.cpp
  test_sensor_check.cpp
  test_slip_monitor.cpp
  test_controller.cpp
  test_tool_identification.cpp)
target_link_libraries(test_controller PRIVATE controller rigid_plant)

# Own binary: it replaces the global operator new to count allocations.
wabench_add_test(test_step_allocation test_step_allocation.cpp)
target_link_libraries(test_step_allocation PRIVATE controller rigid_plant allocation_counter)

add_test(NAME controller_example COMMAND controller_example)
set_tests_properties(controller_example PROPERTIES PASS_REGULAR_EXPRESSION "phase after 1 s: approach")
set_tests_properties(controller_example PROPERTIES LABELS unit)
