# The Debian package of this build folder (cmake/ffmpc_package.cmake): built with cpack, its
# fields and files checked, installed in simulation, run from an extracted root, and lintian.
add_test(NAME deb_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_package.sh ${CMAKE_BINARY_DIR} "${FFMPC_PLUGINS}")
set_tests_properties(deb_package PROPERTIES TIMEOUT 600 LABELS package SKIP_RETURN_CODE 77)
