ffmpc_add_test(test_solver_sqp SOURCES test_sqp.cpp DEPS ffmpc::solver ffmpc_test_support)
# The allocation counter interposes malloc, which the address sanitizer owns: not in that build.
if(NOT FFMPC_SANITIZE)
  ffmpc_add_test(test_solver_sqp_allocations
    SOURCES test_sqp_allocations.cpp ../support/src/allocation_counter.cpp
    DEPS ffmpc::solver ffmpc_test_support)
  ffmpc_add_test(test_solver_iiwa_reach
    SOURCES test_iiwa_reach.cpp ../support/src/allocation_counter.cpp
    DEPS ffmpc::solver ffmpc_test_support)
endif()
ffmpc_add_test(test_solver_csqp SOURCES test_csqp.cpp DEPS ffmpc::solver ffmpc_test_support)
ffmpc_add_test(test_solver_riccati SOURCES test_riccati.cpp DEPS ffmpc::solver)
