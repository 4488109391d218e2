# A task plugin built out of tree against an installed ffmpc: a figure eight traced on the table
# with a force that swings between two levels, `[task] plugin = "figure_eight"`
# (docs/tutorials/task.md).
#   cmake -S examples/figure_eight -B build-f8 -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-f8 && cmake --install build-f8 --prefix <ffmpc prefix>
#   <ffmpc prefix>/bin/ffmpc run examples/figure_eight/figure_eight.toml --out runs/figure_eight
cmake_minimum_required(VERSION 3.25)
project(figure_eight LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
ffmpc_add_plugin(figure_eight SOURCES figure_eight.cpp DEPS ffmpc::mpc)
