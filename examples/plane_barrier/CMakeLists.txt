# A cost term plugin built out of tree against an installed ffmpc: a smooth barrier keeping the
# end effector on one side of a plane, `[[cost]] type = "plane_barrier"`
# (docs/tutorials/cost_term.md).
#   cmake -S examples/plane_barrier -B build-pb -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-pb && cmake --install build-pb --prefix <ffmpc prefix>
#   <ffmpc prefix>/bin/ffmpc study examples/plane_barrier/study_wall.toml
cmake_minimum_required(VERSION 3.25)
project(plane_barrier LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
ffmpc_add_plugin(plane_barrier SOURCES plane_barrier.cpp DEPS ffmpc::ocp)
