# RTDE protocol version 2 (Universal Robots Real-Time Data Exchange): byte I/O, field types, typed
# packages, recipes, stream framing, sockets and the client, plus the field table and the UR status
# codes. Written from Universal Robots' RTDE guide; no third-party RTDE code.
find_package(Threads REQUIRED)

add_library(rtde STATIC
  src/byte_io.cpp
  src/field_type.cpp
  src/fields.cpp
  src/ur_status.cpp
  src/packages/header.cpp
  src/packages/protocol_version.cpp
  src/packages/urcontrol_version.cpp
  src/packages/text_message.cpp
  src/packages/setup.cpp
  src/packages/start_pause.cpp
  src/packages/data_package.cpp
  src/recipe.cpp
  src/framing.cpp
  src/socket.cpp
  src/client.cpp
)
target_include_directories(rtde PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(rtde PUBLIC cxx_std_17)
target_link_libraries(rtde PRIVATE Threads::Threads wabench_warnings)
