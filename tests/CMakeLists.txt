find_package(GTest REQUIRED)
include(GoogleTest)

# ffmpc_add_test(<name> SOURCES ... DEPS ...): one GoogleTest executable, registered with CTest.
function(ffmpc_add_test name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest_main)
  ffmpc_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

ffmpc_add_test(test_core_error SOURCES core/test_error.cpp DEPS ffmpc::core)
