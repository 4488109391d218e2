# A plant plugin built out of tree against an installed ffmpc: the Bullet plant (or any other,
# made by name) with a force sensor that fails for a while, `[plant] plugin = "sensor_fault"`
# (docs/tutorials/plant.md).
#   cmake -S examples/sensor_fault -B build-sf -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-sf && cmake --install build-sf --prefix <ffmpc prefix>
#   <ffmpc prefix>/bin/ffmpc run examples/sensor_fault/sensor_fault.toml --out runs/sensor_fault
cmake_minimum_required(VERSION 3.25)
project(sensor_fault LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
ffmpc_add_plugin(sensor_fault SOURCES sensor_fault.cpp DEPS ffmpc::plant)
