find_package(benchmark REQUIRED)

# ffmpc_add_bench(<topic> SOURCES ... DEPS ...): a Google Benchmark executable `bench_<topic>`
# in the build tree's bench/ folder.
function(ffmpc_add_bench topic)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${topic} ${A_SOURCES})
  target_link_libraries(bench_${topic} PRIVATE ${A_DEPS} benchmark::benchmark)
  set_target_properties(bench_${topic} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  ffmpc_set_warnings(bench_${topic})
endfunction()

# The problem builders shared with the tests (tests/support), also when the tests are not built.
if(NOT TARGET ffmpc_test_support)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_BINARY_DIR}/bench/support)
endif()

# One file per topic: bench/<topic>.cmake declares bench_<topic>.
file(GLOB FFMPC_BENCH_FILES ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT FFMPC_BENCH_FILES)
foreach(file IN LISTS FFMPC_BENCH_FILES)
  include(${file})
endforeach()
