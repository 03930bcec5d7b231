# The Bullet world: UR5e from the URDF (urdfdom) as a btMultiBody, UR-like speedl servo, gripper,
# payload, table and bar; the wrist wrench from contact impulses and Newton-Euler. Behind the
# World facade (world.cpp): building (world_build), the step pipeline (servo, wrench, grasp,
# creep_law) and the contact modes (rigid_grasp, payload_sleep, arm_membership); WorldTruth
# (world_truth) is the read-only ground truth.
add_library(
  bullet_world STATIC
  src/world.cpp
  src/world_params.cpp
  src/world_state.cpp
  src/world_build.cpp
  src/world_truth.cpp
  src/servo.cpp
  src/wrench.cpp
  src/grasp.cpp
  src/creep_law.cpp
  src/rigid_grasp.cpp
  src/payload_sleep.cpp
  src/arm_membership.cpp
  src/urdf_tree.cpp
  src/payload_generator.cpp)
target_include_directories(bullet_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet and urdfdom come in through imported targets, so their headers are SYSTEM (no warnings).
# controller: its header field_rules.hpp carries the rules of WorldParams' field list.
target_link_libraries(bullet_world PUBLIC Eigen3::Eigen robot_model controller PkgConfig::BULLET
                      PRIVATE PkgConfig::URDFDOM analysis wabench_warnings)
