ffmpc_add_module(solver
  SOURCES src/sqp.cpp src/riccati.cpp src/csqp.cpp
  DEPS ffmpc::ocp)
