ffmpc_add_module(core
  SOURCES src/error.cpp
  DEPS fmt::fmt)
