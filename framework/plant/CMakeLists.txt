ffmpc_add_module(plant
  SOURCES src/plant.cpp src/disturbance.cpp src/random.cpp src/sensing.cpp src/actuation.cpp src/torque_pid.cpp
          src/imperfect_plant.cpp src/imperfection_config.cpp src/build_plant.cpp src/safety.cpp
  DEPS ffmpc::core ffmpc::plugin ffmpc::multibody Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
