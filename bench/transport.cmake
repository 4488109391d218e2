# bench_transport: state -> command round trip between two processes over loopback DDS.
if(FFMPC_WITH_DDS)
  ffmpc_add_bench(transport SOURCES ${CMAKE_CURRENT_LIST_DIR}/transport/bench_transport.cpp
    DEPS ffmpc::transport)
  target_compile_definitions(bench_transport PRIVATE FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
