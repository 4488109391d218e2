ffmpc_add_plugin(torque_feedback SOURCES src/torque_feedback.cpp
  DEPS ffmpc::mpc ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core)
