ffmpc_add_test(test_testing_derivatives SOURCES test_derivatives.cpp
  DEPS ffmpc::testing ffmpc_test_support)
