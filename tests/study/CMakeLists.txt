ffmpc_add_test(test_study_tables SOURCES test_study_tables.cpp DEPS ffmpc::experiment
               ffmpc_test_process)
# Real runs (short) through the library and through `ffmpc study`, as a user runs it.
if(TARGET ffmpc_plugin_sim_bullet AND TARGET ffmpc)
  ffmpc_add_test(test_study_runs SOURCES test_study_runs.cpp DEPS ffmpc::experiment
                 ffmpc_test_process ffmpc_test_polishing)
  target_compile_definitions(test_study_runs PRIVATE FFMPC_BINARY="$<TARGET_FILE:ffmpc>")
  add_dependencies(test_study_runs ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_classical
                   ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback ffmpc_plugin_tasks)
  # Plan, shards, merge and resume of one study through `ffmpc study`.
  ffmpc_add_test(test_study_distributed SOURCES test_study_distributed.cpp DEPS ffmpc_test_process)
  target_compile_definitions(test_study_distributed PRIVATE FFMPC_BINARY="$<TARGET_FILE:ffmpc>")
  add_dependencies(test_study_distributed ffmpc ffmpc_plugin_sim_bullet
                   ffmpc_plugin_force_feedback ffmpc_plugin_tasks)
  # What the JSON writers write against what the hand-assembled writer wrote (data/json_before).
  ffmpc_add_test(test_json_formats SOURCES test_json_formats.cpp DEPS ffmpc_test_process)
  target_compile_definitions(test_json_formats PRIVATE FFMPC_BINARY="$<TARGET_FILE:ffmpc>"
                             FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_json_formats ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_force_feedback
                   ffmpc_plugin_tasks)
endif()
