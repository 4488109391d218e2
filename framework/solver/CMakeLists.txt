ffmpc_add_module(solver
  SOURCES src/plan.cpp src/sqp_iterate.cpp src/backward_pass.cpp src/line_search.cpp src/sqp.cpp
          src/riccati.cpp src/csqp.cpp src/standard_solvers.cpp
  DEPS ffmpc::ocp ffmpc::plugin ffmpc::core)
