# The `ffmpc` command, run as a user runs it: exit codes, stdout, stderr.
ffmpc_add_test(test_apps_cli SOURCES test_cli.cpp DEPS ffmpc::core ffmpc_test_process)
target_compile_definitions(test_apps_cli PRIVATE
  FFMPC_BINARY="$<TARGET_FILE:ffmpc>"
  FFMPC_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins"
  FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET ffmpc_plugin_sim_bullet)
  target_compile_definitions(test_apps_cli PRIVATE FFMPC_TEST_HAVE_BULLET)
  add_dependencies(test_apps_cli ffmpc_plugin_sim_bullet ffmpc_plugin_classical)
endif()
add_dependencies(test_apps_cli ffmpc ffmpc_test_plugins ffmpc_plugin_tasks)

# `ffmpc view`: the pages' files and data, its errors and --serve (a real short run and study).
if(TARGET ffmpc_plugin_sim_bullet)
  ffmpc_add_test(test_apps_view SOURCES test_view.cpp DEPS ffmpc::core ffmpc_test_process)
  target_compile_definitions(test_apps_view PRIVATE
    FFMPC_BINARY="$<TARGET_FILE:ffmpc>"
    FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_apps_view ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_tasks)
endif()

# Install into a temporary prefix, build examples/hello_plugin against the installed package,
# install it there and check that the installed `ffmpc plugins` lists it.
add_test(NAME install_out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/hello_plugin
    -DPLUGIN=hello_plugin
    -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/install_out_of_tree
    -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/hello_plugin_check.cmake
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${PROJECT_SOURCE_DIR}/tests/support/out_of_tree_plugin.cmake)
set_tests_properties(install_out_of_tree_plugin PROPERTIES TIMEOUT 300 LABELS install)

# Install into a temporary prefix and run what a user runs (`run` of a shipped config by name,
# `plot`, `study`, `inspect`) with the source and build trees hidden.
add_test(NAME install_user_commands
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/installed_ffmpc.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_user_commands PROPERTIES TIMEOUT 300 LABELS install
  SKIP_RETURN_CODE 77)

# The man page and the bash completion the build writes (apps/CMakeLists.txt).
add_test(NAME man_page COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/man_page.sh $<TARGET_FILE:ffmpc>
  ${FFMPC_MAN_PAGE}.gz)
add_test(NAME bash_completion
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bash_completion.sh $<TARGET_FILE:ffmpc> ${FFMPC_BASH_COMPLETION})
set_tests_properties(man_page bash_completion PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
