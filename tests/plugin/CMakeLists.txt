ffmpc_add_test(test_plugin_registry SOURCES test_registry.cpp DEPS ffmpc::plugin)
target_include_directories(test_plugin_registry PRIVATE ${PROJECT_SOURCE_DIR}/tests/example_plugin)

ffmpc_add_test(test_plugin_loader SOURCES test_loader.cpp DEPS ffmpc::plugin)
target_include_directories(test_plugin_loader PRIVATE ${PROJECT_SOURCE_DIR}/tests/example_plugin)
target_compile_definitions(test_plugin_loader PRIVATE
  FFMPC_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins")
add_dependencies(test_plugin_loader ffmpc_test_plugins)
