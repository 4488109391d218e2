# pytest of the Python package (framework/python), label `python`: skipped with a message when
# the package is not built (FFMPC_WITH_PYTHON=OFF, e.g. the sanitizer build, whose module an
# uninstrumented python cannot load) or pytest / NumPy are missing.
if(NOT FFMPC_WITH_PYTHON)
  return()
endif()
add_executable(multibody_reference multibody_reference.cpp)
target_link_libraries(multibody_reference PRIVATE ffmpc::multibody fmt::fmt)
ffmpc_set_warnings(multibody_reference)

execute_process(COMMAND ${FFMPC_PYTHON} -c "import pytest, numpy" RESULT_VARIABLE missing
  OUTPUT_QUIET ERROR_QUIET)
if(missing)
  add_test(NAME Python.Tests COMMAND ${CMAKE_COMMAND} -E echo
    "skipped: ${FFMPC_PYTHON} lacks pytest or numpy (scripts/bootstrap installs python3-pytest, python3-numpy)")
  set_tests_properties(Python.Tests PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "skipped:")
  return()
endif()
# One CTest test per pytest file, so that ctest -j runs them side by side.
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file IN LISTS python_tests)
  get_filename_component(stem ${file} NAME_WE)
  add_test(NAME Python.${stem}
    COMMAND ${FFMPC_PYTHON} -m pytest -q -p no:cacheprovider ${file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Python.${stem} PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FFMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};FFMPC_BUILD_DIR=${CMAKE_BINARY_DIR};FFMPC_PLUGIN_PATH=;FFMPC_PYTHON_SITE=${CMAKE_INSTALL_PREFIX}/${FFMPC_PYTHON_INSTALL_DIR}")
endforeach()
