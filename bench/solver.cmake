# bench_solver: SQP iteration time on the 7-DoF iiwa reach (tests/support builds the problem).
if(NOT TARGET ffmpc_test_support)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_BINARY_DIR}/bench/support)
endif()
ffmpc_add_bench(solver SOURCES solver/bench_solver.cpp DEPS ffmpc::solver ffmpc_test_support)
