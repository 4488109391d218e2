# Transport tests. Every test runs DDS on the loopback config only (CYCLONEDDS_URI below) and in
# a domain of its own, so that parallel ctest runs never meet each other.
if(NOT FFMPC_WITH_DDS)
  return()
endif()

set(FFMPC_DDS_TEST_ENV
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml")

add_executable(transport_peer transport_peer.cpp)
target_link_libraries(transport_peer PRIVATE ffmpc::transport)
ffmpc_set_warnings(transport_peer)

function(ffmpc_add_transport_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ffmpc::transport ffmpc_test_process GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FFMPC_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>"
    FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} transport_peer)
  ffmpc_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "${FFMPC_DDS_TEST_ENV}" TIMEOUT 120)
endfunction()

ffmpc_add_transport_test(test_transport test_transport.cpp)
ffmpc_add_transport_test(test_transport_affinity test_affinity.cpp)
ffmpc_add_transport_test(test_transport_processes test_transport_processes.cpp)
ffmpc_add_transport_test(test_transport_two_hosts test_transport_two_hosts.cpp)
ffmpc_add_transport_test(test_transport_writer_gate test_writer_gate.cpp)
ffmpc_add_transport_test(test_transport_cdr test_cdr.cpp)
