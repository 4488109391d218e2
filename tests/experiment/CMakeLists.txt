ffmpc_add_test(test_experiment_metrics SOURCES test_metrics.cpp DEPS ffmpc::experiment)
ffmpc_add_test(test_experiment_run_log SOURCES test_run_log.cpp DEPS ffmpc::experiment)
if(FFMPC_WITH_BULLET)
  ffmpc_add_test(test_experiment_closed_loop SOURCES test_closed_loop.cpp
    DEPS ffmpc::experiment ffmpc_test_polishing)
  add_dependencies(test_experiment_closed_loop ffmpc_plugin_sim_bullet ffmpc_plugin_classical ffmpc_plugin_tasks
                   ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback)
  # A contact model without calc_diff (numerical derivatives) against its analytic ones.
  ffmpc_add_test(test_experiment_numerical_derivatives SOURCES test_numerical_derivatives.cpp
    DEPS ffmpc::experiment ffmpc::plugin ffmpc_test_polishing)
  target_compile_definitions(test_experiment_numerical_derivatives PRIVATE
    FFMPC_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins")
  add_dependencies(test_experiment_numerical_derivatives ffmpc_plugin_sim_bullet
                   ffmpc_plugin_force_feedback ffmpc_plugin_tasks ffmpc_test_plugins)
endif()
# plans.bin of real runs through scripts/plans.py, against log.csv and timing.csv (needs NumPy).
if(FFMPC_WITH_BULLET)
  execute_process(COMMAND /usr/bin/python3 -c "import numpy" RESULT_VARIABLE numpy_missing
    OUTPUT_QUIET ERROR_QUIET)
  if(numpy_missing)
    add_test(NAME Experiment.PlansFileOfRealRuns COMMAND ${CMAKE_COMMAND} -E echo
      "skipped: /usr/bin/python3 lacks numpy (scripts/bootstrap installs python3-numpy)")
    set_tests_properties(Experiment.PlansFileOfRealRuns PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  else()
    add_test(NAME Experiment.PlansFileOfRealRuns
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plans.py $<TARGET_FILE:ffmpc>
              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plans_runs)
    set_tests_properties(Experiment.PlansFileOfRealRuns PROPERTIES TIMEOUT 120
      ENVIRONMENT "FFMPC_PLUGIN_PATH=")
  endif()
endif()
