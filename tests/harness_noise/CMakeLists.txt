# wabench sensor-noise: the estimate on the sensor model's output through a trace.
wabench_add_test(test_sensor_noise test_sensor_noise.cpp)
target_link_libraries(test_sensor_noise PRIVATE sensor_noise sensor_model trace)

