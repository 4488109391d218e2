find_package(tomlplusplus REQUIRED)

ffmpc_add_module(core
  SOURCES src/error.cpp src/config.cpp src/log.cpp src/json.cpp src/atomic_file.cpp src/parameters.cpp
  # Eigen: parameters.hpp reads vectors of a config into Eigen vectors.
  # nlohmann-json: json.hpp's Json is the value type of the JSON writers' and readers' APIs.
  DEPS fmt::fmt Eigen3::Eigen nlohmann_json::nlohmann_json
  # toml++ stays behind the ConfigView API: plugins and apps never include it.
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

# Eigen's fixed-size types change layout with the vector instruction set: code built against an
# installed ffmpc must be compiled for the same one, so the installed targets carry the flags of
# the instruction set this build used (FFMPC_ARCH resolved, cmake/ffmpc_arch.cmake).
target_compile_options(ffmpc_core INTERFACE "$<INSTALL_INTERFACE:${FFMPC_ARCH_FLAGS}>")
