# wabench sensor-noise: the estimate on the sensor model's output through a trace (unit), and on
# a simulated trial's trace (physics: it runs the Bullet world).
wabench_add_test(test_sensor_noise test_sensor_noise.cpp)
target_link_libraries(test_sensor_noise PRIVATE sensor_noise sensor_model trace robot_config)

wabench_add_test(test_sensor_noise_trial test_sensor_noise_trial.cpp LABEL physics)
target_link_libraries(test_sensor_noise_trial PRIVATE sensor_noise trial trace)
target_compile_definitions(test_sensor_noise_trial PRIVATE
                           WABENCH_SWEEPS_DIR="${PROJECT_SOURCE_DIR}/sweeps")

# The command on the representative scenario's trace (scenario_paper_representative writes it):
# its start-up tare window (the third sample on: the first two carry the reading from before the
# physics' first step) and the longest still stretch found by itself.
set(representative_trace ${CMAKE_BINARY_DIR}/scenarios/paper_representative/trace.csv)
add_test(NAME sensor_noise_tare_window
         COMMAND $<TARGET_FILE:wabench> sensor-noise ${representative_trace} --from 0.006 --to 0.498)
add_test(NAME sensor_noise_found_stretch
         COMMAND $<TARGET_FILE:wabench> sensor-noise ${representative_trace})
set_tests_properties(sensor_noise_tare_window sensor_noise_found_stretch PROPERTIES LABELS e2e
                     FIXTURES_REQUIRED scenario_run_paper_representative
                     PASS_REGULAR_EXPRESSION "controller.sensor.force_noise_std_N = 0\\.(09|1)")
