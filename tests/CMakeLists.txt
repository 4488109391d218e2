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

# Each tests/<module>/CMakeLists.txt registers the tests of one module (or plugin).
file(GLOB FFMPC_TEST_DIRS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT FFMPC_TEST_DIRS)
foreach(dir IN LISTS FFMPC_TEST_DIRS)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
