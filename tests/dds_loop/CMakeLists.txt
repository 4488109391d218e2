# The experiment split over two processes (ffmpc plant, ffmpc controller) over Cyclone DDS, on
# the loopback config only, in DDS domains 40-62, 64, 72-81 (the transport tests use others).
if(NOT FFMPC_WITH_DDS OR NOT TARGET ffmpc_plugin_sim_bullet)
  return()
endif()
add_executable(test_dds_loop test_dds_loop.cpp)
target_link_libraries(test_dds_loop PRIVATE ffmpc::transport ffmpc_test_process GTest::gtest_main)
target_compile_definitions(test_dds_loop PRIVATE FFMPC_EXE="$<TARGET_FILE:ffmpc>"
  FFMPC_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}"
  FFMPC_PLUGIN_DIR="$<TARGET_FILE_DIR:ffmpc_plugin_classical>")
add_dependencies(test_dds_loop ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_classical ffmpc_plugin_tasks
                 ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback)
ffmpc_set_warnings(test_dds_loop)
# The DDS Security ones (keys made at test time by scripts/dds_security_keys) are labelled `dds`.
gtest_discover_tests(test_dds_loop WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  TEST_FILTER "-Security.*:*_secure"
  PROPERTIES ENVIRONMENT
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml" TIMEOUT 300)
gtest_discover_tests(test_dds_loop WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  TEST_FILTER "Security.*:*_secure"
  PROPERTIES ENVIRONMENT
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml" TIMEOUT 300
  LABELS dds)

# The split loop's pieces in one process (framework/split): the plans on the wire.
add_executable(test_split_loop test_split_loop.cpp)
target_link_libraries(test_split_loop PRIVATE ffmpc::split ffmpc_test_polishing GTest::gtest_main)
add_dependencies(test_split_loop ffmpc_plugin_sim_bullet ffmpc_plugin_classical ffmpc_plugin_tasks
                 ffmpc_plugin_torque_feedback ffmpc_plugin_force_feedback)
ffmpc_set_warnings(test_split_loop)
gtest_discover_tests(test_split_loop WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300)

# What a failed solve sends: a cost term that turns NaN (tests/example_plugin/nan_cost.cpp), in
# process and through `ffmpc run`, `ffmpc plant` + `ffmpc controller` (DDS domain 77).
add_executable(test_bad_plans test_bad_plans.cpp)
target_link_libraries(test_bad_plans PRIVATE ffmpc::experiment ffmpc::plugin ffmpc_test_polishing
  ffmpc_test_process GTest::gtest_main)
target_compile_definitions(test_bad_plans PRIVATE FFMPC_EXE="$<TARGET_FILE:ffmpc>"
  FFMPC_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}" FFMPC_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins")
add_dependencies(test_bad_plans ffmpc ffmpc_plugin_sim_bullet ffmpc_plugin_classical
                 ffmpc_plugin_nan_cost)
ffmpc_set_warnings(test_bad_plans)
gtest_discover_tests(test_bad_plans WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml" TIMEOUT 300)

# The reference driver in C (examples/driver_c), driven by `ffmpc controller` (DDS domain 64).
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/driver_c ${CMAKE_BINARY_DIR}/examples/driver_c)
add_executable(test_driver_c test_driver_c.cpp)
target_link_libraries(test_driver_c PRIVATE ffmpc_test_process GTest::gtest_main)
target_compile_definitions(test_driver_c PRIVATE FFMPC_EXE="$<TARGET_FILE:ffmpc>"
  FFMPC_DRIVER_C="$<TARGET_FILE:driver_c>" FFMPC_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_driver_c ffmpc driver_c ffmpc_plugin_classical ffmpc_plugin_tasks)
ffmpc_set_warnings(test_driver_c)
gtest_discover_tests(test_driver_c WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml" TIMEOUT 300)
