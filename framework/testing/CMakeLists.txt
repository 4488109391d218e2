ffmpc_add_module(testing
  SOURCES src/derivatives.cpp
  DEPS ffmpc::core ffmpc::ocp ffmpc::mpc Eigen3::Eigen)
