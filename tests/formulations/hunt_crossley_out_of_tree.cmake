# cmake -DBUILD_DIR=... -DSOURCE_DIR=<examples/hunt_crossley> -DWORK_DIR=... -DCONFIG=... -P ...
# Installs ffmpc into a temporary prefix, builds the Hunt-Crossley contact model plugin against
# the installed package (find_package(ffmpc)), installs it there, then runs the installed
# `ffmpc check --derivatives` on the force-feedback config with the model.
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${prefix})
set(plugins ${prefix}/lib/ffmpc/plugins)
foreach(p force_feedback hunt_crossley)
  if(NOT EXISTS ${plugins}/ffmpc_plugin_${p}.so)
    message(FATAL_ERROR "not installed: ${plugins}/ffmpc_plugin_${p}.so")
  endif()
endforeach()
# (The config's force cost is 1D: the 3D model is checked in tree, test_mpc_contact_model.)
run(${prefix}/bin/ffmpc check --derivatives ${CONFIG} --set controller.contact.model=hunt_crossley
  --set "controller.contact.stiffness=[4500.0]" --set "controller.contact.damping=[9000.0]")
file(REMOVE_RECURSE ${WORK_DIR})
