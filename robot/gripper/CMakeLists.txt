# A Robotiq 2F gripper over the Robotiq URCap's ASCII server (port 63352 on the robot): the
# protocol's parser and formatter, and a client with its own poll thread whose command() and
# state() are real-time safe.
find_package(Threads REQUIRED)

add_library(gripper STATIC src/robotiq_protocol.cpp src/robotiq_socket_gripper.cpp)
target_include_directories(gripper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(gripper PUBLIC cxx_std_17)
target_link_libraries(gripper PRIVATE rtde Threads::Threads wabench_warnings)
