# `cmake --install` puts the libraries, public headers, plugins (lib/ffmpc/plugins), the ffmpc
# binary and this CMake package; an out-of-tree plugin then does find_package(ffmpc) and
# ffmpc_add_plugin() (examples/hello_plugin).
include(CMakePackageConfigHelpers)
install(EXPORT ffmpcTargets NAMESPACE ffmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffmpc)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ffmpcConfig.cmake.in
  ${CMAKE_BINARY_DIR}/ffmpcConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffmpc
  PATH_VARS FFMPC_INSTALL_PLUGINDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ffmpcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ffmpcConfig.cmake ${CMAKE_BINARY_DIR}/ffmpcConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/ffmpc_plugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffmpc)

# What a user runs besides the binary, in the layout of the source tree so that the configs'
# relative paths (../robots/*.urdf, cyclonedds/*.xml, trajectories/*.csv) resolve unchanged:
# share/ffmpc/{configs,robots,scripts}. `ffmpc run NAME` finds share/ffmpc/configs/NAME.toml,
# `ffmpc plot` the scripts (docs/architecture.md, "Installed layout").
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs ${PROJECT_SOURCE_DIR}/robots
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ffmpc)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${PROJECT_SOURCE_DIR}/scripts/plot_study.py
  ${PROJECT_SOURCE_DIR}/scripts/plotting.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ffmpc/scripts)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
