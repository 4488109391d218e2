cmake_minimum_required(VERSION 3.25)
project(ffmpc VERSION 0.1.0 DESCRIPTION "Force-feedback model-predictive control" LANGUAGES C CXX)

option(FFMPC_WITH_BULLET "Build the Bullet plant plugin" ON)
option(FFMPC_WITH_DDS "Build the Cyclone DDS transport" ON)
option(FFMPC_BUILD_TESTS "Build the tests" ON)
option(FFMPC_BUILD_BENCH "Build the benchmarks" ON)
option(FFMPC_WITH_PYTHON "Build the Python package (pybind11, for /usr/bin/python3)" ON)
# The instruction set everything is compiled for (-march=<FFMPC_ARCH>): "native" (the host CPU)
# for a developer build, e.g. "x86-64-v3" or "x86-64" for a portable one.
set(FFMPC_ARCH native CACHE STRING "Instruction set to compile for (-march=...): native, x86-64-v3, x86-64, ...")
option(FFMPC_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Plugins land in their own folder so that the loader finds them without an install.
set(FFMPC_PLUGIN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins)
# Plugins install beside the framework's libraries, in ffmpc/plugins of their folder.
set(FFMPC_PLUGIN_SUBDIR ffmpc/plugins)
set(FFMPC_INSTALL_PLUGINDIR ${CMAKE_INSTALL_LIBDIR}/${FFMPC_PLUGIN_SUBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_compile_options(-march=${FFMPC_ARCH})
if(FFMPC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
# Our own code treats warnings as errors; an out-of-tree plugin decides for itself.
set(FFMPC_WARNINGS_AS_ERRORS ON)
include(ffmpc_arch)
include(ffmpc_helpers)
include(ffmpc_plugin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 QUIET)
if(NOT nlohmann_json_FOUND)
  message(FATAL_ERROR "nlohmann-json 3.10 or later not found: install nlohmann-json3-dev "
                      "(scripts/bootstrap installs it)")
endif()

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(apps)
if(FFMPC_WITH_PYTHON)
  add_subdirectory(framework/python)
endif()

if(FFMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FFMPC_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(ffmpc_install)
include(ffmpc_package)
