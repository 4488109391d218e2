ffmpc_add_plugin(classical SOURCES src/classical.cpp
  DEPS ffmpc::mpc ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core)
