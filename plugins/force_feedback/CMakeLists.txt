ffmpc_add_plugin(force_feedback SOURCES src/force_feedback.cpp
  DEPS ffmpc::mpc ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core)
