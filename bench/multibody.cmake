ffmpc_add_bench(multibody SOURCES multibody/bench_multibody.cpp DEPS ffmpc::multibody)
target_compile_definitions(bench_multibody PRIVATE FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
