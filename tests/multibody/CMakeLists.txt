ffmpc_add_test(test_multibody_model SOURCES test_model.cpp DEPS ffmpc::multibody)
ffmpc_add_test(test_multibody_dynamics SOURCES test_dynamics.cpp DEPS ffmpc::multibody)
