ffmpc_add_module(solver
  SOURCES src/sqp.cpp src/riccati.cpp
  DEPS ffmpc::ocp)
