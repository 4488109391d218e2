ffmpc_add_module(plugin
  SOURCES src/registry.cpp src/loader.cpp
  # abi.hpp records Eigen's instruction sets and alignment in each plugin's descriptor.
  DEPS ffmpc::core Eigen3::Eigen
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
# Seen by plugins too (abi.hpp records the framework version a plugin was built against).
target_compile_definitions(ffmpc_plugin PUBLIC FFMPC_VERSION="${PROJECT_VERSION}")
# Where the loader looks without any configuration, from the folder this library was loaded from:
# the build tree's plugin folder when it is the build tree's lib/, else ffmpc/plugins beside it.
target_compile_definitions(ffmpc_plugin PRIVATE
  FFMPC_BUILD_LIB_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}"
  FFMPC_ARCH="${FFMPC_ARCH}"
  FFMPC_BUILD_PLUGIN_DIR="${FFMPC_PLUGIN_OUTPUT_DIRECTORY}"
  FFMPC_PLUGIN_SUBDIR="${FFMPC_PLUGIN_SUBDIR}")
