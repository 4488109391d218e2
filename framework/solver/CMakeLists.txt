ffmpc_add_module(solver
  SOURCES src/sqp.cpp
  DEPS ffmpc::ocp)
