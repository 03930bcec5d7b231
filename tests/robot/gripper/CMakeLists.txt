# The Robotiq URCap socket protocol's parser and formatter (pure; the client against the
# virtual UR5e's server is tested in tests/harness_virtual_robot).
wabench_add_test(test_robotiq_protocol test_robotiq_protocol.cpp)
target_link_libraries(test_robotiq_protocol PRIVATE gripper)
