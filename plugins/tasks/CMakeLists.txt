# The tasks, as a static library so that tests use them without loading the plugin.
add_library(ffmpc_tasks STATIC src/schedule.cpp src/polishing.cpp src/tracking.cpp
  src/force_profile.cpp src/trajectory_file.cpp)
target_include_directories(ffmpc_tasks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ffmpc_tasks PUBLIC ffmpc::mpc ffmpc::ocp ffmpc::core Eigen3::Eigen)
set_target_properties(ffmpc_tasks PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
ffmpc_set_warnings(ffmpc_tasks)

ffmpc_add_plugin(tasks SOURCES src/plugin.cpp DEPS ffmpc_tasks ffmpc::plugin)
