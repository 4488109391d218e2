# An out-of-tree ffmpc plugin, built against an installed ffmpc:
#   cmake -S examples/hello_plugin -B build-hello -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-hello && cmake --install build-hello --prefix <ffmpc prefix>
#   ffmpc plugins        # lists 'hello_plugin' (or set FFMPC_PLUGIN_PATH=build-hello)
cmake_minimum_required(VERSION 3.25)
project(hello_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
# The plugin's name is hello_plugin: the file is ffmpc_plugin_hello_plugin.so.
ffmpc_add_plugin(hello_plugin SOURCES hello_plugin.cpp DEPS ffmpc::plugin)
