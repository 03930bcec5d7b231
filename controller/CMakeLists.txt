# The controller of the paper as a pure library: Eigen and the standard library only.
add_library(controller STATIC
  src/admittance.cpp
  src/com_estimator.cpp
  src/sensor_check.cpp
  src/slip_monitor.cpp
  src/staged_lift.cpp
  src/excited_check.cpp
  src/com_window.cpp
  src/controller.cpp
  src/grip.cpp
  src/mass_estimator.cpp
  src/params.cpp
  src/placement.cpp
  src/tool_identification.cpp
  src/wrench_conditioning.cpp)
target_include_directories(controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(controller PUBLIC Eigen3::Eigen PRIVATE wabench_warnings)

# The README's minimal example; CI builds and runs it.
add_executable(controller_example examples/minimal.cpp)
target_link_libraries(controller_example PRIVATE controller wabench_warnings)
