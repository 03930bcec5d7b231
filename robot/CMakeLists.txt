# The UR5e itself: its model, the controller's JSON configuration, the RTDE client, the Robotiq
# gripper client, the runner.
foreach(part model config rtde gripper trace runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
