ffmpc_add_module(ocp
  SOURCES src/state.cpp src/signals.cpp src/dynamics.cpp src/cost.cpp src/action.cpp
          src/problem.cpp src/costs/signal_regularisation.cpp
          src/costs/frame_costs.cpp src/costs/static_torque_regularisation.cpp
          src/standard_costs.cpp src/constraints.cpp
  DEPS ffmpc::core ffmpc::plugin ffmpc::multibody Eigen3::Eigen)
