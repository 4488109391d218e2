# Included by tests/support/out_of_tree_plugin.cmake: the installed ffmpc runs the example's
# sensor-fault config with the installed plant plugin, which makes sim_bullet through the
# registry, to the end (Cli.ASensorFaultPlant... checks the fault in the log).
set(out ${WORK_DIR}/run)
run(${prefix}/bin/ffmpc run ${SOURCE_DIR}/sensor_fault.toml --out ${out})
file(READ ${out}/summary.json summary)
string(JSON completed GET "${summary}" completed)
string(JSON plans_ok GET "${summary}" plans ok)
string(JSON t_end GET "${summary}" t_end_s)
message(STATUS "sensor_fault: completed ${completed}, plans ok ${plans_ok}, t = ${t_end} s")
if(NOT completed STREQUAL "ON" OR NOT plans_ok STREQUAL "ON")
  message(FATAL_ERROR "sensor_fault: the run did not complete on good plans:\n${summary}")
endif()
