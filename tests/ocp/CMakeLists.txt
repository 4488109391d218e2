ffmpc_add_test(test_ocp_costs SOURCES test_costs.cpp DEPS ffmpc::ocp ffmpc::testing
  ffmpc_test_support)
ffmpc_add_test(test_ocp_standard_costs SOURCES test_standard_costs.cpp
  DEPS ffmpc::ocp ffmpc_test_support)
ffmpc_add_test(test_ocp_action SOURCES test_action.cpp DEPS ffmpc::ocp ffmpc::testing
  ffmpc_test_support)
ffmpc_add_test(test_ocp_numerical_cost SOURCES test_numerical_cost.cpp
  DEPS ffmpc::ocp ffmpc::testing ffmpc_test_support)
