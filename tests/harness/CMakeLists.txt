wabench_add_test(test_sensor_model test_sensor_model.cpp)
target_link_libraries(test_sensor_model PRIVATE sensor_model)

# Own binary: it replaces the global operator new to count allocations.
wabench_add_test(test_sensor_allocation test_sensor_allocation.cpp)
target_link_libraries(test_sensor_allocation PRIVATE sensor_model allocation_counter)
