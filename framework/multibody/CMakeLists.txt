find_package(urdfdom REQUIRED)

ffmpc_add_module(multibody
  SOURCES
    src/model.cpp
    src/data.cpp
  DEPS ffmpc::core Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model tinyxml)
