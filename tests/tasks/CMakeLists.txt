ffmpc_add_test(test_tasks_schedule SOURCES test_schedule.cpp DEPS ffmpc_tasks)
ffmpc_add_test(test_tasks_tracking SOURCES test_tracking.cpp DEPS ffmpc_tasks)
