# The virtual UR5e: an RTDE server and script port in front of a RobotBackend, executing the
# runner's register protocol in real time (see include/harness/virtual_robot/*.hpp).
find_package(Threads REQUIRED)

add_library(virtual_robot STATIC
  src/rtde_fields.cpp
  src/script_program.cpp
  src/rigid_plant_backend.cpp
  src/output_values.cpp
  src/virtual_ur5e_server.cpp
  src/server_cycle.cpp
  src/rtde_session.cpp
  src/script_port.cpp
  src/fault_schedule.cpp
  src/robotiq_socket_server.cpp
)
target_include_directories(virtual_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# rtde, rigid_plant and gripper are PUBLIC: the headers use their types (gripper: the Robotiq
# URCap's socket protocol and the 2F-140's ranges). runner gives the register numbers of the
# script's protocol.
target_link_libraries(virtual_robot PUBLIC controller rtde rigid_plant gripper
                      PRIVATE runner Threads::Threads wabench_warnings)

# The Bullet simulation behind the server (`wabench serve`); a library of its own so the
# sanitizer build of the unit tests does not need Bullet.
add_library(virtual_robot_bullet STATIC src/bullet_backend.cpp)
target_link_libraries(virtual_robot_bullet PUBLIC virtual_robot trial PRIVATE wabench_warnings)
