# UR5e model: DH kinematics, Jacobian, analytic IK, DLS (Eigen only), plus the URDF of the arm with
# its wrist sensor and a 2F-140-class gripper.
add_library(robot_model STATIC src/ur5e_kinematics.cpp)
target_include_directories(robot_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(robot_model PUBLIC Eigen3::Eigen PRIVATE controller wabench_warnings)
# Where consumers (tests, harness) find ur5e_2f140.urdf: WABENCH_URDF_DIR "/.../robot/model/urdf".
target_compile_definitions(robot_model PUBLIC WABENCH_URDF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/urdf")
