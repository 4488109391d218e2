# Read by cpack before it packages anything (CPACK_PROJECT_CONFIG_FILE): a package runs on other
# machines, so it must not carry the build host's instruction set (SIGILL elsewhere, and plugins
# built against it would get that machine's Eigen layout) nor the sanitizers' runtime.
if(CPACK_FFMPC_ARCH STREQUAL "native")
  message(FATAL_ERROR "ffmpc: refusing to package a build with FFMPC_ARCH=native (the build "
    "host's instruction set); configure a build folder with -DFFMPC_ARCH=x86-64-v3 (or x86-64) "
    "and run cpack there")
endif()
if(CPACK_FFMPC_SANITIZE)
  message(FATAL_ERROR "ffmpc: refusing to package a build with FFMPC_SANITIZE=ON; configure one "
    "without the sanitizers")
endif()
