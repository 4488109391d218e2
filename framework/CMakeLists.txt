# One CMake target per module; dependencies point one way:
# core <- multibody <- ocp <- solver <- mpc <- experiment; plant and transport beside mpc.
add_subdirectory(core)
