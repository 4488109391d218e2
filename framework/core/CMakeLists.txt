find_package(tomlplusplus REQUIRED)

ffmpc_add_module(core
  SOURCES src/error.cpp src/config.cpp src/log.cpp
  DEPS fmt::fmt
  # toml++ stays behind the ConfigView API: plugins and apps never include it.
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
