ffmpc_add_module(experiment
  SOURCES src/metrics.cpp src/run_log.cpp
  DEPS ffmpc::core Eigen3::Eigen)
