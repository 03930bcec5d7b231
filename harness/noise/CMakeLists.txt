# The sensor's white noise and drift from a still stretch of a trace (wabench sensor-noise).
add_library(sensor_noise STATIC src/sensor_noise.cpp src/noise_fit.cpp)
target_include_directories(sensor_noise PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sensor_noise PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE controller trace wabench_warnings)
