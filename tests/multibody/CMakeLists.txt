ffmpc_add_test(test_multibody_model SOURCES test_model.cpp DEPS ffmpc::multibody)
ffmpc_add_test(test_multibody_dynamics SOURCES test_dynamics.cpp DEPS ffmpc::multibody)
ffmpc_add_test(test_multibody_derivatives SOURCES test_derivatives.cpp DEPS ffmpc::multibody)
# Counting allocations interposes malloc, which the address sanitizer owns: not in that build.
if(NOT FFMPC_SANITIZE)
  ffmpc_add_test(test_multibody_allocations SOURCES test_allocations.cpp DEPS ffmpc::multibody)
endif()

# MuJoCo as an independent reference. Debian's mujocoConfig.cmake names a missing qhull include
# folder, so the library is found directly.
find_library(FFMPC_MUJOCO_LIBRARY mujoco)
find_path(FFMPC_MUJOCO_INCLUDE mujoco/mujoco.h)
if(FFMPC_MUJOCO_LIBRARY AND FFMPC_MUJOCO_INCLUDE)
  ffmpc_add_test(test_multibody_mujoco SOURCES test_mujoco.cpp
    DEPS ffmpc::multibody ${FFMPC_MUJOCO_LIBRARY})
  target_include_directories(test_multibody_mujoco SYSTEM PRIVATE ${FFMPC_MUJOCO_INCLUDE})
else()
  message(STATUS "MuJoCo not found: test_multibody_mujoco is not built")
endif()

# `ffmpc inspect`, run as a user would (the command exists once apps/ffmpc is built).
if(TARGET ffmpc)
  ffmpc_add_test(test_ffmpc_inspect SOURCES test_inspect.cpp DEPS ffmpc::multibody
                 ffmpc_test_process)
  target_compile_definitions(test_ffmpc_inspect PRIVATE FFMPC_BINARY="$<TARGET_FILE:ffmpc>")
  add_dependencies(test_ffmpc_inspect ffmpc)
endif()
