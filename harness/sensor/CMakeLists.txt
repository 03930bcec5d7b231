# The simulator's sensor model: physics truth -> what a UR5e reports (noise, bias, drift,
# quantization, saturation, latency). Its JSON form uses robot/config's field reader.
add_library(sensor_model STATIC src/sensor_model.cpp)
target_include_directories(sensor_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# robot_config is PUBLIC: the header declares the JSON functions (nlohmann::json, ConfigError).
target_link_libraries(sensor_model PUBLIC controller robot_config PRIVATE wabench_warnings)
