ffmpc_add_module(mpc
  SOURCES src/schedule.cpp
  DEPS ffmpc::core Eigen3::Eigen)
