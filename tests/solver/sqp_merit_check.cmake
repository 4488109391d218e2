# Included by tests/support/out_of_tree_plugin.cmake: the installed ffmpc lists the solver plugin
# beside the built-in solvers, and runs the classical polishing config (CONFIG) with it.
run(${prefix}/bin/ffmpc plugins --json)
foreach(name sqp csqp sqp_merit)
  plugins_provide("${run_output}" solver ${name} listed)
  if(NOT listed)
    message(FATAL_ERROR "`ffmpc plugins --json` lists no solver '${name}':\n${run_output}")
  endif()
endforeach()
set(out ${WORK_DIR}/run)
run(${prefix}/bin/ffmpc run ${CONFIG} --set "controller.solver=\"sqp_merit\""
  --set plant.duration=${DURATION} --out ${out})
file(READ ${out}/summary.json summary)
string(JSON plans GET "${summary}" solver plans)
string(JSON converged GET "${summary}" solver converged_plans)
string(JSON position_error GET "${summary}" E_P_mm)
message(STATUS "sqp_merit: ${converged} of ${plans} plans converged, E_P = ${position_error} mm")
# Every plan of the run made, (nearly) all converged, and the tool on the circle as with the
# built-in "sqp" (E_P = 7.514 mm on this run).
if(plans LESS ${MIN_PLANS} OR converged LESS ${MIN_CONVERGED})
  message(FATAL_ERROR "sqp_merit: ${converged} of ${plans} plans converged")
endif()
if(position_error GREATER ${MAX_POSITION_ERROR_MM})
  message(FATAL_ERROR "sqp_merit: E_P = ${position_error} mm > ${MAX_POSITION_ERROR_MM} mm")
endif()
