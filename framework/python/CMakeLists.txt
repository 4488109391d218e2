# The `ffmpc` Python package (docs/python.md) for Debian's /usr/bin/python3: the pure-Python part
# in ffmpc/ and the extension module _ffmpc, laid out in ${CMAKE_BINARY_DIR}/python/ffmpc so that
# `PYTHONPATH=build/python` imports it from the build tree, and installed where that Python finds
# it (FFMPC_PYTHON_INSTALL_DIR).
set(FFMPC_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${FFMPC_PYTHON})
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "FFMPC_WITH_PYTHON: pybind11 was not found (scripts/bootstrap installs "
    "pybind11-dev, python3-dev, python3-numpy); or configure with -DFFMPC_WITH_PYTHON=OFF")
endif()

set(package_dir ${CMAKE_BINARY_DIR}/python/ffmpc)
# NO_EXTRAS: no link-time optimisation or stripping (the framework's libraries have neither).
pybind11_add_module(_ffmpc MODULE NO_EXTRAS src/module.cpp src/arrays.cpp src/multibody.cpp
  src/experiment.cpp src/models.cpp src/costs.cpp src/controller.cpp src/ocp.cpp)
# The experiment half links the `ffmpc` command's own session and run code (apps/ffmpc), so that
# ffmpc.run goes through the same steps as `ffmpc run`.
target_link_libraries(_ffmpc PRIVATE ffmpc_commands ffmpc::multibody fmt::fmt)
target_compile_definitions(_ffmpc PRIVATE FFMPC_VERSION="${PROJECT_VERSION}")
set_target_properties(_ffmpc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
ffmpc_set_warnings(_ffmpc)

# The pure-Python files, copied beside the module at build time.
set(python_files __init__.py experiment.py models.py ocp.py _ffmpc.pyi py.typed)
foreach(f IN LISTS python_files)
  add_custom_command(OUTPUT ${package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/${f} ${package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/${f})
  list(APPEND package_outputs ${package_dir}/${f})
endforeach()
add_custom_target(ffmpc_python_files ALL DEPENDS ${package_outputs})
add_dependencies(_ffmpc ffmpc_python_files)

set(FFMPC_PYTHON_INSTALL_DIR
  lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
  CACHE STRING "Where the ffmpc package installs, relative to the prefix (Debian's site folder)")
# From the installed package to the framework's libraries.
cmake_path(RELATIVE_PATH CMAKE_INSTALL_FULL_LIBDIR
  BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX}/${FFMPC_PYTHON_INSTALL_DIR}/ffmpc
  OUTPUT_VARIABLE module_to_libdir)
set_target_properties(_ffmpc PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_libdir}")
install(TARGETS _ffmpc LIBRARY DESTINATION ${FFMPC_PYTHON_INSTALL_DIR}/ffmpc)
list(TRANSFORM python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/)
install(FILES ${python_files} DESTINATION ${FFMPC_PYTHON_INSTALL_DIR}/ffmpc)
