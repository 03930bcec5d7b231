# JSON configuration of the controller (and later of scenes and sweeps): a separate target that
# the control code never includes.
add_library(robot_config STATIC src/json_fields.cpp src/controller_config.cpp
                               src/trial_config_sections.cpp src/tool_identification.cpp)
target_include_directories(robot_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(robot_config PUBLIC controller nlohmann_json::nlohmann_json CLI11::CLI11
                      PRIVATE wabench_warnings)
