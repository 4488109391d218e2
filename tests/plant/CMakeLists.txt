ffmpc_add_test(test_plant_imperfections SOURCES test_imperfections.cpp DEPS ffmpc::plant)
ffmpc_add_test(test_plant_imperfection_config SOURCES test_imperfection_config.cpp DEPS ffmpc::plant)
ffmpc_add_test(test_plant_safety SOURCES test_safety.cpp DEPS ffmpc::plant)
ffmpc_add_test(test_plant_disturbance SOURCES test_disturbance.cpp DEPS ffmpc::plant)
