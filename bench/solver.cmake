# bench_solver: SQP iteration time on the 7-DoF iiwa reach (tests/support builds the problem).
ffmpc_add_bench(solver SOURCES solver/bench_solver.cpp DEPS ffmpc::solver ffmpc_test_support)
