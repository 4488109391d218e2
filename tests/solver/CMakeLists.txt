ffmpc_add_test(test_solver_sqp SOURCES test_sqp.cpp DEPS ffmpc::solver ffmpc_test_support)
# The allocation counter interposes malloc, which the address sanitizer owns: not in that build.
if(NOT FFMPC_SANITIZE)
  ffmpc_add_test(test_solver_sqp_allocations
    SOURCES test_sqp_allocations.cpp ../support/src/allocation_counter.cpp
    DEPS ffmpc::solver ffmpc_test_support)
  ffmpc_add_test(test_solver_iiwa_reach
    SOURCES test_iiwa_reach.cpp ../support/src/allocation_counter.cpp
    DEPS ffmpc::solver ffmpc_test_support)
endif()
ffmpc_add_test(test_solver_csqp SOURCES test_csqp.cpp DEPS ffmpc::solver ffmpc_test_support)
ffmpc_add_test(test_solver_riccati SOURCES test_riccati.cpp DEPS ffmpc::solver)
ffmpc_add_test(test_solver_manifold_state SOURCES test_manifold_state.cpp DEPS ffmpc::solver)

# The out-of-tree solver example (examples/sqp_merit), built against the installed package and run
# on the classical polishing config (not in the sanitizer build: the out-of-tree program is not
# instrumented).
if(NOT FFMPC_SANITIZE)
  add_test(NAME sqp_merit_out_of_tree
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/sqp_merit
      -DPLUGIN=sqp_merit
      -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/sqp_merit_out_of_tree
      -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/sqp_merit_check.cmake
      -DCONFIG=${PROJECT_SOURCE_DIR}/configs/polishing_classical.toml
      -DDURATION=4.0 -DMIN_PLANS=2000 -DMIN_CONVERGED=1900 -DMAX_POSITION_ERROR_MM=8.0
      -DGENERATOR=${CMAKE_GENERATOR}
      -DCXX=${CMAKE_CXX_COMPILER}
      -P ${PROJECT_SOURCE_DIR}/tests/support/out_of_tree_plugin.cmake)
  set_tests_properties(sqp_merit_out_of_tree PROPERTIES TIMEOUT 300 LABELS install)
endif()
