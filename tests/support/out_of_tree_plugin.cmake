# cmake -DBUILD_DIR=... -DSOURCE_DIR=<examples/NAME> -DPLUGIN=NAME -DWORK_DIR=... -DCHECK=<file>
#       -DGENERATOR=... -DCXX=... -P out_of_tree_plugin.cmake
# Installs ffmpc into a temporary prefix, builds the example plugin against the installed package
# (find_package(ffmpc)), installs it there, then includes CHECK, which runs the installed ffmpc
# (${prefix}/bin/ffmpc) with the plugin through run(), and checks the keys of the example's configs
# against that ffmpc's config reference (scripts/config_keys.py).
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# In OUT: TRUE when an entry of `ffmpc plugins --json`'s list (JSON) provides KIND NAME.
function(plugins_provide json kind name out)
  set(${out} FALSE PARENT_SCOPE)
  string(JSON entries LENGTH "${json}")
  math(EXPR last "${entries} - 1")
  foreach(i RANGE ${last})
    string(JSON provided LENGTH "${json}" ${i} provides)
    if(provided EQUAL 0)
      continue()
    endif()
    math(EXPR last_provided "${provided} - 1")
    foreach(k RANGE ${last_provided})
      string(JSON k_kind GET "${json}" ${i} provides ${k} kind)
      string(JSON k_name GET "${json}" ${i} provides ${k} name)
      if(k_kind STREQUAL kind AND k_name STREQUAL name)
        set(${out} TRUE PARENT_SCOPE)
        return()
      endif()
    endforeach()
  endforeach()
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${prefix})
set(plugins ${prefix}/lib/ffmpc/plugins)
if(NOT EXISTS ${plugins}/ffmpc_plugin_${PLUGIN}.so)
  message(FATAL_ERROR "not installed: ${plugins}/ffmpc_plugin_${PLUGIN}.so")
endif()
include(${CHECK})
# The example's own configs use only keys declared by the framework or by the plugins the
# installed ffmpc loads (its config reference with the example installed).
file(GLOB_RECURSE example_configs ${SOURCE_DIR}/*.toml)
if(example_configs)
  run(${prefix}/bin/ffmpc config-reference --out ${WORK_DIR}/config.md)
  run(/usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/../../scripts/config_keys.py ${WORK_DIR}/config.md
    ${SOURCE_DIR})
endif()
file(REMOVE_RECURSE ${WORK_DIR})
