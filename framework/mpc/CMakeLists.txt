# The mpc module needs the ocp module; skip it while a checkout does not have ocp yet.
if(NOT TARGET ffmpc::ocp)
  message(STATUS "ffmpc: framework/mpc skipped (no ffmpc::ocp target)")
  return()
endif()

ffmpc_add_module(mpc
  SOURCES src/formulation.cpp src/contact_model.cpp
  DEPS ffmpc::core ffmpc::plugin ffmpc::multibody ffmpc::ocp Eigen3::Eigen)
