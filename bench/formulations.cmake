# The contact-phase OCP and the MPC loop's measurements come from tests/support (contact_ocp.hpp).
ffmpc_add_bench(formulations SOURCES formulations/bench_formulations.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/src/allocation_counter.cpp
  DEPS ffmpc::experiment ffmpc::mpc ffmpc::solver ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core
  ffmpc_test_support)
target_compile_definitions(bench_formulations PRIVATE FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FFMPC_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(bench_formulations ffmpc_plugin_classical ffmpc_plugin_torque_feedback
  ffmpc_plugin_force_feedback)
