# A solver plugin built out of tree against an installed ffmpc: the SQP with another line search
# through the public extension point (ffmpc/solver/line_search.hpp), selectable with
# `[controller] solver = "sqp_merit"`.
#   cmake -S examples/sqp_merit -B build-merit -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-merit && cmake --install build-merit --prefix <ffmpc prefix>
#   <ffmpc prefix>/bin/ffmpc run configs/polishing_classical.toml --set controller.solver=\"sqp_merit\"
cmake_minimum_required(VERSION 3.25)
project(sqp_merit LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
# The installed targets carry ffmpc's instruction set (its FFMPC_ARCH), so the plugin's Eigen
# types have the same layout as the framework's.
ffmpc_add_plugin(sqp_merit SOURCES sqp_merit.cpp DEPS ffmpc::solver)
