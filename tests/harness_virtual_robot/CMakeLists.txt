# The virtual UR5e: field dictionary, script recognition and register program, and the server
# over loopback with the RTDE client (ports from 0, no fixed sleeps).
find_package(Threads REQUIRED)

wabench_add_test(test_virtual_robot
  test_rtde_fields.cpp
  test_script_program.cpp
  test_virtual_ur5e_server.cpp
)
target_link_libraries(test_virtual_robot PRIVATE virtual_robot rtde rigid_plant runner
                      Threads::Threads)
