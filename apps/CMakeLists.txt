# The `ffmpc` command: one file per subcommand under apps/ffmpc/, each registering itself (see
# apps/ffmpc/commands.hpp). New files are picked up without editing this list.
find_package(CLI11 REQUIRED)

file(GLOB FFMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/*.cpp)
list(REMOVE_ITEM FFMPC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/main.cpp)
# The subcommands, their config validators and the session helpers without main(): the command
# and the config fuzz target (tests/fuzz) link the same objects, so both validate alike.
add_library(ffmpc_commands OBJECT ${FFMPC_APP_SOURCES})
# The pages of `ffmpc view` (html, js, css), embedded into the program.
file(GLOB FFMPC_VIEWER_ASSETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/viewer/*)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
          "-DFILES=${FFMPC_VIEWER_ASSETS}" -P ${PROJECT_SOURCE_DIR}/cmake/ffmpc_embed_files.cmake
  DEPENDS ${FFMPC_VIEWER_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/ffmpc_embed_files.cmake
  COMMENT "Embedding the pages of ffmpc view"
  VERBATIM)
target_sources(ffmpc_commands PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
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

# The man page and the bash completion, written by ffmpc itself from its command-line definitions
# (`ffmpc manual`, `ffmpc completion`), so that they list every subcommand and option it has.
set(FFMPC_MAN_PAGE ${CMAKE_BINARY_DIR}/share/man/man1/ffmpc.1)
set(FFMPC_BASH_COMPLETION ${CMAKE_BINARY_DIR}/share/bash-completion/completions/ffmpc)
add_custom_command(OUTPUT ${FFMPC_MAN_PAGE} ${FFMPC_MAN_PAGE}.gz ${FFMPC_BASH_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/man/man1
          ${CMAKE_BINARY_DIR}/share/bash-completion/completions
  COMMAND sh -c "\"$0\" manual >\"$1\" && gzip -9nkf \"$1\" && \"$0\" completion >\"$2\""
          $<TARGET_FILE:ffmpc> ${FFMPC_MAN_PAGE} ${FFMPC_BASH_COMPLETION}
  DEPENDS ffmpc
  COMMENT "Writing the ffmpc man page and bash completion"
  VERBATIM)
add_custom_target(ffmpc_shell_files ALL DEPENDS ${FFMPC_MAN_PAGE}.gz ${FFMPC_BASH_COMPLETION})
# tests/apps checks both.
set(FFMPC_MAN_PAGE ${FFMPC_MAN_PAGE} PARENT_SCOPE)
set(FFMPC_BASH_COMPLETION ${FFMPC_BASH_COMPLETION} PARENT_SCOPE)
install(FILES ${FFMPC_MAN_PAGE}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${FFMPC_BASH_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
