ffmpc_add_test(test_plant_imperfections SOURCES test_imperfections.cpp DEPS ffmpc::plant)
