# FFMPC_ARCH_FLAGS: the compiler flags that FFMPC_ARCH stands for, for the installed package.
# "native" is resolved to the host's CPU and its feature flags as the compiler sees them, so that
# a plugin built against the installed ffmpc on another machine gets the same instruction set
# (Eigen's fixed-size types change layout with it), not that machine's own.
if(FFMPC_ARCH STREQUAL "native")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native "-###" -E -x c++ /dev/null
    ERROR_VARIABLE driver_output OUTPUT_QUIET RESULT_VARIABLE rc)
  string(REGEX MATCH "[^\n]*cc1plus[^\n]*" compiler_line "${driver_output}")
  string(REGEX MATCHALL " \"?-m[a-z0-9=._-]+\"?" flags "${compiler_line}")
  set(FFMPC_ARCH_FLAGS "")
  foreach(flag IN LISTS flags)
    string(REGEX REPLACE "[ \"]" "" flag "${flag}")
    # The tuning and the 64-bit mode are no part of the instruction set.
    if(NOT flag MATCHES "^-m(tune=|64$)")
      list(APPEND FFMPC_ARCH_FLAGS ${flag})
    endif()
  endforeach()
  if(NOT rc EQUAL 0 OR NOT FFMPC_ARCH_FLAGS MATCHES "-march=")
    message(FATAL_ERROR "FFMPC_ARCH=native: cannot ask ${CMAKE_CXX_COMPILER} what -march=native "
      "means here; set FFMPC_ARCH to an instruction set (e.g. x86-64-v3)")
  endif()
else()
  set(FFMPC_ARCH_FLAGS -march=${FFMPC_ARCH})
endif()
