# cmake -DBUILD_DIR=... -DSOURCE_DIR=<examples/plane_barrier> -DWORK_DIR=... -P ...
# Installs ffmpc into a temporary prefix, builds the plane barrier cost term plugin against the
# installed package (find_package(ffmpc)) with the commands of docs/tutorials/cost_term.md,
# installs it there, then runs the example's study (shortened) with the installed `ffmpc`.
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
if(NOT EXISTS ${prefix}/lib/ffmpc/plugins/ffmpc_plugin_plane_barrier.so)
  message(FATAL_ERROR "not installed: ${prefix}/lib/ffmpc/plugins/ffmpc_plugin_plane_barrier.so")
endif()
# Both variants must run to the end (a failed run makes the study exit 1).
run(${prefix}/bin/ffmpc study ${SOURCE_DIR}/study_wall.toml --set plant.duration=4.0
  --out ${WORK_DIR}/study)
file(REMOVE_RECURSE ${WORK_DIR})
