find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)

ffmpc_add_module(multibody
  SOURCES
    src/aba.cpp
    src/aba_derivatives.cpp
    src/crba.cpp
    src/data.cpp
    src/frames.cpp
    src/jacobian.cpp
    src/kinematics.cpp
    src/kinematics_derivatives.cpp
    src/lock_joints.cpp
    src/minverse.cpp
    src/model.cpp
    src/rnea.cpp
    src/rnea_derivatives.cpp
    src/robot_setup.cpp
    src/static_torque.cpp
    src/urdf.cpp
  DEPS ffmpc::core Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model console_bridge::console_bridge tinyxml)
target_sources(ffmpc_multibody PRIVATE src/contact_dynamics.cpp)
