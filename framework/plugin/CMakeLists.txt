ffmpc_add_module(plugin
  SOURCES src/registry.cpp src/loader.cpp
  # abi.hpp records Eigen's instruction sets and alignment in each plugin's descriptor.
  DEPS ffmpc::core Eigen3::Eigen
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
# Seen by plugins too (abi.hpp records the framework version a plugin was built against).
target_compile_definitions(ffmpc_plugin PUBLIC FFMPC_VERSION="${PROJECT_VERSION}")
# Where the loader looks without any configuration: the build tree's plugin folder (for programs
# of this build tree) and the install's plugin folder relative to the program's bin/ folder.
target_compile_definitions(ffmpc_plugin PRIVATE
  FFMPC_BUILD_ROOT="${CMAKE_BINARY_DIR}"
  FFMPC_ARCH="${FFMPC_ARCH}"
  FFMPC_BUILD_PLUGIN_DIR="${FFMPC_PLUGIN_OUTPUT_DIRECTORY}"
  FFMPC_INSTALL_PLUGIN_DIR="${FFMPC_INSTALL_PLUGINDIR}")
