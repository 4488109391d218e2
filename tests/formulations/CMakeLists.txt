ffmpc_add_test(test_formulations SOURCES test_formulations.cpp test_consistency.cpp
  DEPS ffmpc::mpc ffmpc::solver ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core)
target_compile_definitions(test_formulations PRIVATE
  FFMPC_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_formulations ffmpc_plugin_classical ffmpc_plugin_torque_feedback
  ffmpc_plugin_force_feedback)
