# Shared helpers of the tests and benchmarks: hand-written dynamics, a free-space robot dynamics
# over the multibody model, test cost terms.
add_library(ffmpc_test_support STATIC src/linear_dynamics.cpp src/free_dynamics.cpp
  src/iiwa_reach.cpp src/dense_qp.cpp src/pendulum_swing_up.cpp)
target_include_directories(ffmpc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffmpc_test_support PUBLIC ffmpc::ocp ffmpc::multibody)
ffmpc_set_warnings(ffmpc_test_support)

# The child-process helper of the tests that start programs (header only: no link to the
# framework).
add_library(ffmpc_test_process INTERFACE)
target_include_directories(ffmpc_test_process INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# ffmpc_test/json.hpp: the tests read the JSON ffmpc writes with nlohmann-json.
target_link_libraries(ffmpc_test_process INTERFACE nlohmann_json::nlohmann_json)

# The project's configs and plugins as `ffmpc run` opens them, for the closed-loop tests (with
# GoogleTest: its failures are test failures; not built where bench/ adds this folder alone).
if(TARGET GTest::gtest)
  add_library(ffmpc_test_polishing STATIC src/polishing_config.cpp)
  target_include_directories(ffmpc_test_polishing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(ffmpc_test_polishing PUBLIC ffmpc::core ffmpc::plugin
                        PRIVATE ffmpc::ocp ffmpc::solver GTest::gtest)
  ffmpc_set_warnings(ffmpc_test_polishing)
endif()
