# Shared helpers of the tests and benchmarks: hand-written dynamics and test cost terms.
add_library(ffmpc_test_support STATIC src/linear_dynamics.cpp)
target_include_directories(ffmpc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffmpc_test_support PUBLIC ffmpc::ocp)
ffmpc_set_warnings(ffmpc_test_support)
