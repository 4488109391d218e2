# The Bullet plant, double precision (the -float64 build of Bullet).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET_FLOAT64 REQUIRED IMPORTED_TARGET bullet-float64)

# The plant itself, as a static library so that tests use it without loading the plugin.
add_library(ffmpc_sim_bullet STATIC src/bullet_plant.cpp)
target_include_directories(ffmpc_sim_bullet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ffmpc_sim_bullet PUBLIC ffmpc::plant ffmpc::multibody PkgConfig::BULLET_FLOAT64
  PRIVATE fmt::fmt)
set_target_properties(ffmpc_sim_bullet PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
ffmpc_set_warnings(ffmpc_sim_bullet)

ffmpc_add_plugin(sim_bullet SOURCES src/plugin.cpp DEPS ffmpc_sim_bullet ffmpc::plugin)
