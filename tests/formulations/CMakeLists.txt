ffmpc_add_test(test_formulations SOURCES test_formulations.cpp test_consistency.cpp
  test_constraints.cpp
  DEPS ffmpc::testing ffmpc::mpc ffmpc::solver ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core
  ffmpc_test_support)
target_compile_definitions(test_formulations PRIVATE
  FFMPC_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_formulations ffmpc_plugin_classical ffmpc_plugin_torque_feedback
  ffmpc_plugin_force_feedback)

# Zero heap allocations after setup (calc, calc_diff, warm-started solves). The counter interposes
# malloc, which the address sanitizer owns: not in that build.
if(NOT FFMPC_SANITIZE)
  ffmpc_add_test(test_formulations_allocations
    SOURCES test_allocations.cpp ../support/src/allocation_counter.cpp
    DEPS ffmpc::experiment ffmpc::mpc ffmpc::solver ffmpc::ocp ffmpc::multibody ffmpc::plugin
      ffmpc::core ffmpc_test_support ffmpc_test_polishing)
  target_compile_definitions(test_formulations_allocations PRIVATE
    FFMPC_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
  add_dependencies(test_formulations_allocations ffmpc_plugin_classical
    ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback ffmpc_plugin_tasks)
endif()

# The Hunt-Crossley contact model, built out of tree against the installed package (not in the
# sanitizer build: the out-of-tree program is not instrumented, and the ASan runtime must come first).
if(NOT FFMPC_SANITIZE)
  add_test(NAME hunt_crossley_out_of_tree
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/hunt_crossley
      -DPLUGIN=hunt_crossley
      -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/hunt_crossley_out_of_tree
      -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/hunt_crossley_check.cmake
      -DCONFIG=${PROJECT_SOURCE_DIR}/configs/polishing_force_feedback.toml
      -DGENERATOR=${CMAKE_GENERATOR}
      -DCXX=${CMAKE_CXX_COMPILER}
      -P ${PROJECT_SOURCE_DIR}/tests/support/out_of_tree_plugin.cmake)
  set_tests_properties(hunt_crossley_out_of_tree PROPERTIES TIMEOUT 300 LABELS install)
endif()
