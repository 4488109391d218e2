# One CMake target per module; dependencies point one way:
# core <- multibody <- ocp <- solver <- mpc <- experiment; plant and transport beside mpc; split on
# experiment and transport; testing (the derivative checker) on ocp and mpc.
set(FFMPC_MODULES core plugin multibody ocp solver plant mpc experiment testing)
if(FFMPC_WITH_DDS)
  list(APPEND FFMPC_MODULES transport split)
endif()
foreach(module IN LISTS FFMPC_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
