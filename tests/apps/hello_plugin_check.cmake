# Included by tests/support/out_of_tree_plugin.cmake for examples/hello_plugin: the installed
# package's files, the installed `ffmpc plugins` listing the plugin from its own prefix, and
# nothing of the build tree in the installed command.
foreach(f bin/ffmpc include/ffmpc/core/config.hpp include/ffmpc/plugin/abi.hpp
    lib/cmake/ffmpc/ffmpcConfig.cmake lib/cmake/ffmpc/ffmpc_plugin.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
set(plugin ${plugins}/ffmpc_plugin_hello_plugin.so)
# The installed ffmpc finds plugins of its own prefix without any environment.
run(${CMAKE_COMMAND} -E env --unset=FFMPC_PLUGIN_PATH ${prefix}/bin/ffmpc plugins --json)
# The plugin's entry, every key and value as `ffmpc plugins` lists them (EQUAL: the same JSON).
set(expected "{\"name\": \"hello_plugin\", \"file\": \"${plugin}\", \"version\": \"1.0.0\", \"abi\": 4, \"shadowed\": false, \"provides\": [{\"kind\": \"greeting\", \"name\": \"hello\"}]}")
set(found FALSE)
string(JSON entries LENGTH "${run_output}")
math(EXPR last "${entries} - 1")
foreach(i RANGE ${last})
  string(JSON entry GET "${run_output}" ${i})
  string(JSON same EQUAL "${entry}" "${expected}")
  if(same)
    set(found TRUE)
  endif()
endforeach()
if(NOT found)
  message(FATAL_ERROR "`ffmpc plugins --json` does not list the sample plugin:\n${run_output}")
endif()
# Nothing of the build tree leaks into the installed command (whose prefix is inside the build
# tree here, the harder case).
file(MAKE_DIRECTORY ${BUILD_DIR}/plugins)
run(${CMAKE_COMMAND} -E env --unset=FFMPC_PLUGIN_PATH ${prefix}/bin/ffmpc plugins)
string(FIND "${run_output}" "(build tree)" build_tree)
if(NOT build_tree EQUAL -1)
  message(FATAL_ERROR "the installed ffmpc searches the build tree:\n${run_output}")
endif()
string(FIND "${run_output}" "${BUILD_DIR}/plugins" leaked)
if(NOT leaked EQUAL -1)
  message(FATAL_ERROR "the installed ffmpc loaded plugins from the build tree:\n${run_output}")
endif()
