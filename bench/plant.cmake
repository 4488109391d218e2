# bench_plant: one plant cycle of the Bullet plant, bare and behind the imperfections.
if(TARGET ffmpc_sim_bullet)
  ffmpc_add_bench(plant SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_plant.cpp
    DEPS ffmpc_sim_bullet ffmpc::multibody)
  target_compile_definitions(bench_plant PRIVATE FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
