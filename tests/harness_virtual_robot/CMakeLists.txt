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

# `wabench serve --fault` schedules (rigid plant, loopback).
target_sources(test_virtual_robot PRIVATE test_fault_schedule.cpp)

# The Bullet backend is run_trial's simulation (no sockets; physics label, not sanitized).
wabench_add_test(test_bullet_backend test_bullet_backend.cpp LABEL physics)
target_link_libraries(test_bullet_backend PRIVATE virtual_robot_bullet trial runner)
target_compile_definitions(test_bullet_backend PRIVATE
                           WABENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The runner against the Bullet simulation in real time over loopback: faults while moving and
# setup faults in one process; ur5e_rtde_runner against `wabench serve` as processes. Real time,
# so each case runs alone (SERIAL).
wabench_add_test(test_runner_faults test_runner_faults.cpp LABEL e2e SERIAL)
target_link_libraries(test_runner_faults PRIVATE virtual_robot_bullet runner Threads::Threads)
target_compile_definitions(test_runner_faults PRIVATE WABENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

wabench_add_test(test_runner_e2e test_runner_e2e.cpp LABEL e2e SERIAL)
target_link_libraries(test_runner_e2e PRIVATE trial virtual_robot runner trace hardware)
target_compile_definitions(test_runner_e2e PRIVATE WABENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           WABENCH_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_runner_e2e wabench ur5e_rtde_runner)

# A bad `wabench serve` option is an error naming it, exit code 2, before anything is served.
add_test(NAME wabench_serve_bad_fault
         COMMAND sh -c "out=$('$<TARGET_FILE:wabench>' serve '${PROJECT_SOURCE_DIR}/sweeps/virtual_ur5e.json' --port-rtde 0 --port-script 0 --fault explode@1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q \"fault 'explode@1': unknown fault\"")
set_tests_properties(wabench_serve_bad_fault PROPERTIES LABELS e2e)

# The Robotiq URCap socket: the runner's gripper client against the virtual UR5e's gripper
# server over loopback (rigid plant and a scripted gripper, no Bullet).
# With a grip force raised while closed, through the socket and through the URCap program the
# virtual UR5e executes (runner: its gripper filter, recipes and program).
wabench_add_test(test_robotiq_socket test_robotiq_socket.cpp test_gripper_regrip.cpp)
target_link_libraries(test_robotiq_socket PRIVATE virtual_robot gripper rigid_plant rtde runner
                      allocation_counter Threads::Threads)

# `wabench serve --port-gripper 0`: the gripper client against the served Bullet gripper
# (processes, real time: alone).
wabench_add_test(test_robotiq_serve test_robotiq_serve.cpp LABEL e2e SERIAL)
target_link_libraries(test_robotiq_serve PRIVATE gripper)
target_compile_definitions(test_robotiq_serve PRIVATE WABENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           WABENCH_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_robotiq_serve wabench)
