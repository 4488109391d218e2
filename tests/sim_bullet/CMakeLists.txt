if(TARGET ffmpc_sim_bullet)
  ffmpc_add_test(test_sim_bullet SOURCES test_sim_bullet.cpp
    DEPS ffmpc_sim_bullet ffmpc::multibody ffmpc::plugin)
  add_dependencies(test_sim_bullet ffmpc_plugin_sim_bullet)
  target_compile_definitions(test_sim_bullet PRIVATE
    FFMPC_SIM_BULLET_PLUGIN="$<TARGET_FILE:ffmpc_plugin_sim_bullet>")
endif()
