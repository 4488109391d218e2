ffmpc_add_test(test_experiment_metrics SOURCES test_metrics.cpp DEPS ffmpc::experiment)
ffmpc_add_test(test_experiment_run_log SOURCES test_run_log.cpp DEPS ffmpc::experiment)
