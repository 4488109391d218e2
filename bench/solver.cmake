# bench_solver: SQP iteration time on the 7-DoF iiwa reach (tests/support builds the problem).
# Its node_bytes counter reads the heap through tests/support's allocation counter.
ffmpc_add_bench(solver SOURCES solver/bench_solver.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/src/allocation_counter.cpp
  DEPS ffmpc::solver ffmpc_test_support)
