# The equality baseline: 4 s of the polishing experiment with each formulation (and force_feedback
# with per-node phase switching), run by the `ffmpc` command; every column of every row of log.csv
# must equal the committed baseline of the build's instruction set to 1e-12 (README.md here).
if(FFMPC_WITH_BULLET)
  ffmpc_add_test(test_regression SOURCES test_regression.cpp DEPS ffmpc_test_process)
  target_compile_definitions(test_regression PRIVATE
    FFMPC_BINARY="$<TARGET_FILE:ffmpc>"
    FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FFMPC_REGRESSION_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
  add_dependencies(test_regression ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_classical
                   ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback ffmpc_plugin_tasks)
endif()
