ffmpc_add_test(test_core_error SOURCES test_error.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_config SOURCES test_config.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_json SOURCES test_json.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_atomic_file SOURCES test_atomic_file.cpp DEPS ffmpc::core)
