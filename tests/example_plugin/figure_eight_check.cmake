# Included by tests/support/out_of_tree_plugin.cmake: the installed ffmpc runs the example's
# figure-eight config with the installed task plugin through the first figure eight and its
# tracking is sane (Cli.AFigureEightTaskTracesItsPath checks the path the log records).
set(out ${WORK_DIR}/run)
run(${prefix}/bin/ffmpc run ${SOURCE_DIR}/figure_eight.toml --set plant.duration=7.0 --out ${out})
file(READ ${out}/summary.json summary)
string(JSON position_error GET "${summary}" E_P_mm)
string(JSON force_error GET "${summary}" E_lambda_N)
message(STATUS "figure_eight: E_P = ${position_error} mm, E_lambda = ${force_error} N")
if(NOT position_error LESS 5.0 OR NOT force_error LESS 3.0)
  message(FATAL_ERROR "figure_eight: E_P = ${position_error} mm (< 5), "
    "E_lambda = ${force_error} N (< 3)")
endif()
