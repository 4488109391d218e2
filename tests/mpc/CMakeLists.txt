ffmpc_add_test(test_mpc_schedule SOURCES test_schedule.cpp DEPS ffmpc::mpc)
