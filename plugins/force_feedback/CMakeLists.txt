ffmpc_add_plugin(force_feedback SOURCES src/force_feedback.cpp src/linear_contact_model.cpp
  DEPS ffmpc::mpc ffmpc::ocp ffmpc::multibody ffmpc::plugin ffmpc::core)
