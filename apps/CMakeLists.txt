# The `ffmpc` command: one file per subcommand under apps/ffmpc/, each registering itself (see
# apps/ffmpc/commands.hpp). New files are picked up without editing this list.
find_package(CLI11 REQUIRED)

file(GLOB FFMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/*.cpp)
list(REMOVE_ITEM FFMPC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/main.cpp)
# The subcommands, their config validators and the session helpers without main(): the command
# and the config fuzz target (tests/fuzz) link the same objects, so both validate alike.
add_library(ffmpc_commands OBJECT ${FFMPC_APP_SOURCES})
target_include_directories(ffmpc_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc)
# The command links every framework module that exists.
foreach(module core plugin multibody ocp solver plant mpc experiment transport split testing)
  if(TARGET ffmpc_${module})
    target_link_libraries(ffmpc_commands PUBLIC ffmpc::${module})
  endif()
endforeach()
target_link_libraries(ffmpc_commands PUBLIC CLI11::CLI11)
ffmpc_set_warnings(ffmpc_commands)

add_executable(ffmpc ffmpc/main.cpp)
target_link_libraries(ffmpc PRIVATE ffmpc_commands)
ffmpc_set_warnings(ffmpc)
install(TARGETS ffmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# docs/config.md is the config reference with every in-tree plugin built (tests/docs checks it):
# `cmake --build build --target config_reference` regenerates it.
set(FFMPC_PLUGIN_TARGETS ${FFMPC_PLUGINS})
list(TRANSFORM FFMPC_PLUGIN_TARGETS PREPEND ffmpc_plugin_)
add_custom_target(config_reference
  COMMAND ${CMAKE_COMMAND} -E env FFMPC_PLUGIN_PATH= $<TARGET_FILE:ffmpc> config-reference
          --out ${PROJECT_SOURCE_DIR}/docs/config.md
  DEPENDS ffmpc ${FFMPC_PLUGIN_TARGETS}
  COMMENT "Writing docs/config.md"
  VERBATIM)
