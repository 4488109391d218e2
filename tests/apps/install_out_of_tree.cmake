# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_out_of_tree.cmake
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/ffmpc include/ffmpc/core/config.hpp include/ffmpc/plugin/abi.hpp
    lib/cmake/ffmpc/ffmpcConfig.cmake lib/cmake/ffmpc/ffmpc_plugin.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${prefix})

set(plugin ${prefix}/lib/ffmpc/plugins/ffmpc_plugin_hello_plugin.so)
if(NOT EXISTS ${plugin})
  message(FATAL_ERROR "the sample plugin was not installed to ${plugin}")
endif()
# The installed ffmpc finds plugins of its own prefix without any environment.
run(${CMAKE_COMMAND} -E env --unset=FFMPC_PLUGIN_PATH ${prefix}/bin/ffmpc plugins --json)
string(FIND "${run_output}"
  "{\"name\": \"hello_plugin\", \"file\": \"${plugin}\", \"version\": \"1.0.0\", \"abi\": 3, \"shadowed\": false, \"provides\": [{\"kind\": \"greeting\", \"name\": \"hello\"}]}"
  found)
if(found EQUAL -1)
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
file(REMOVE_RECURSE ${WORK_DIR})
