ffmpc_add_test(test_mpc_contact_model SOURCES test_contact_model.cpp
  DEPS ffmpc::mpc ffmpc::plugin ffmpc::testing)
target_compile_definitions(test_mpc_contact_model PRIVATE
  FFMPC_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins"
  FFMPC_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_mpc_contact_model ffmpc_test_plugins ffmpc_plugin_force_feedback)
