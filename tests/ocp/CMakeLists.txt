ffmpc_add_test(test_ocp_costs SOURCES test_costs.cpp DEPS ffmpc::ocp ffmpc_test_support)
