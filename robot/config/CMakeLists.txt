# JSON configuration of the controller (and later of scenes and sweeps): a separate target that
# the control code never includes.
# The trial config's JSON Schema (wabench schema writes it; a test keeps it current), compiled in
# so the runner checks the simulator's sections without reading a file at run time.
set(TRIAL_CONFIG_SCHEMA_FILE ${CMAKE_CURRENT_SOURCE_DIR}/trial_config.schema.json)
file(READ ${TRIAL_CONFIG_SCHEMA_FILE} TRIAL_CONFIG_SCHEMA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TRIAL_CONFIG_SCHEMA_FILE})
configure_file(src/trial_config_schema.cpp.in trial_config_schema.cpp @ONLY)

add_library(robot_config STATIC src/json_fields.cpp src/controller_config.cpp
                               src/trial_config_sections.cpp src/tool_identification.cpp
                               src/json_schema.cpp
                               ${CMAKE_CURRENT_BINARY_DIR}/trial_config_schema.cpp)
target_include_directories(robot_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(robot_config PUBLIC
                           WABENCH_TRIAL_CONFIG_SCHEMA_FILE="${TRIAL_CONFIG_SCHEMA_FILE}")
target_link_libraries(robot_config PUBLIC controller nlohmann_json::nlohmann_json CLI11::CLI11
                      PRIVATE valijson wabench_warnings)
