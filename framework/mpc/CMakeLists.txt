ffmpc_add_module(mpc
  SOURCES src/formulation.cpp src/contact_model.cpp src/task.cpp src/controller.cpp
          src/constraints.cpp src/rigid_dynamics.cpp src/second_order.cpp src/build_controller.cpp
          src/plan_prediction.cpp
  DEPS ffmpc::core ffmpc::plugin ffmpc::multibody ffmpc::ocp ffmpc::solver Eigen3::Eigen)
