# Shared helpers of the tests and benchmarks: hand-written dynamics, a free-space robot dynamics
# over the multibody model, test cost terms.
add_library(ffmpc_test_support STATIC src/linear_dynamics.cpp src/free_dynamics.cpp
  src/iiwa_reach.cpp src/dense_qp.cpp)
target_include_directories(ffmpc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffmpc_test_support PUBLIC ffmpc::ocp ffmpc::multibody)
ffmpc_set_warnings(ffmpc_test_support)
