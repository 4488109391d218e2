ffmpc_add_test(test_tasks_schedule SOURCES test_schedule.cpp DEPS ffmpc_tasks)
ffmpc_add_test(test_tasks_tracking SOURCES test_tracking.cpp DEPS ffmpc_tasks)
if(FFMPC_WITH_BULLET)
  ffmpc_add_test(test_tasks_runs SOURCES test_task_runs.cpp
    DEPS ffmpc::experiment ffmpc_test_polishing)
  add_dependencies(test_tasks_runs ffmpc_plugin_sim_bullet ffmpc_plugin_force_feedback
                   ffmpc_plugin_tasks)
endif()
