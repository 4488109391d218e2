# A study on a real single-node Slurm (root, slurm-wlm and munge: scripts/bootstrap --with slurm;
# skipped with a message otherwise).
if(TARGET ffmpc_plugin_sim_bullet AND TARGET ffmpc)
  add_test(NAME SlurmStudy.AnArrayOfShardsAndAMergeGiveTheTablesOfALocalRun
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_study.sh $<TARGET_FILE:ffmpc>
                   ${PROJECT_SOURCE_DIR}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(SlurmStudy.AnArrayOfShardsAndAMergeGiveTheTablesOfALocalRun
                       PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
