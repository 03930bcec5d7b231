# Simulation, trial runner, sweeps and the wabench CLI.

# A physics-free plant for controller tests and the demo (the Bullet world replaces it for trials).
add_subdirectory(rigid_plant)

# The sensor model between the physics and the controller input.
add_subdirectory(sensor)

# Result statistics and writers.
add_subdirectory(results)

# Analytic models the simulation is validated against.
add_subdirectory(analysis)

# The sensor's noise and drift from a still stretch of a trace.
add_subdirectory(noise)

# The Bullet world.
add_subdirectory(world)

# The closed-loop trial.
add_subdirectory(trial)

# Monte Carlo sweeps.
add_subdirectory(sweep)

# Recorded runs: metrics, replay, the simulated twin.
add_subdirectory(hardware)

# The virtual UR5e: RTDE server and script port for the hardware runner.
add_subdirectory(virtual_robot)

# The wabench command line and the controller demo.
add_subdirectory(apps)
