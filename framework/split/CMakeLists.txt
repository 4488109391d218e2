# The experiment split over two processes (`ffmpc plant`, `ffmpc controller`): the DDS command
# channel of the plant's side and the wire form of the controller's plans. Built only with
# FFMPC_WITH_DDS.
ffmpc_add_module(split
  SOURCES src/split_loop.cpp
  DEPS ffmpc::core ffmpc::experiment ffmpc::transport Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
