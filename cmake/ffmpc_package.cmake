# `cpack -G DEB` in a build folder: the Debian package ffmpc_<version>_<arch>.deb of what
# `cmake --install` installs, under /usr (docs/architecture.md, "Installed layout"). Only a portable build is packaged:
# cmake/ffmpc_cpack_checks.cmake refuses FFMPC_ARCH=native and sanitizer builds.
set(FFMPC_PACKAGE_MAINTAINER "ffmpc maintainers <maintainers@users.noreply.ffmpc.example>"
  CACHE STRING "Maintainer field of the Debian package: NAME <EMAIL>")
set(FFMPC_PACKAGE_HOMEPAGE "" CACHE STRING "Homepage field of the Debian package (none when empty)")

set(CPACK_PACKAGE_NAME ffmpc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "force-feedback model-predictive control of robots in contact")
set(CPACK_PACKAGE_DESCRIPTION "\
ffmpc runs model-predictive control of torque-controlled robots in contact:
the classical, torque-feedback and force-feedback formulations of Kleff et al.
(2024), a Bullet plant with a safety layer, randomized studies, and the same
experiment split over two processes with Cyclone DDS. Formulations, contact
models, cost terms, tasks, solvers and plants are plugins named in a TOML
config; plugins build against the CMake package installed with it.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${FFMPC_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${FFMPC_PACKAGE_HOMEPAGE}")
# The libraries' Debian packages come from dpkg-shlibdeps; `ffmpc plot` runs python3 with
# matplotlib, which no ELF file records.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib")
# A plugin built against the installed CMake package needs what ffmpcConfig.cmake finds.
# libjs-three: the three.js `ffmpc view` copies beside its pages.
set(FFMPC_PACKAGE_RECOMMENDS libeigen3-dev libfmt-dev nlohmann-json3-dev libjs-three)
if(FFMPC_WITH_DDS)
  list(APPEND FFMPC_PACKAGE_RECOMMENDS cyclonedds-dev)
endif()
list(JOIN FFMPC_PACKAGE_RECOMMENDS ", " CPACK_DEBIAN_PACKAGE_RECOMMENDS)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, g++, bash-completion")
# The framework's libraries are in /usr/lib with their SONAME: the shlibs file lets other
# packages depend on them, the trigger runs ldconfig after dpkg installs or removes them.
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/cmake/debian/triggers)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_FFMPC_ARCH "${FFMPC_ARCH}")
set(CPACK_FFMPC_SANITIZE "${FFMPC_SANITIZE}")
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_SOURCE_DIR}/cmake/ffmpc_cpack_checks.cmake)

# What Debian asks of every package's /usr/share/doc/ffmpc: the copyright and a changelog whose
# entry is this version (dated at configure time, or by SOURCE_DATE_EPOCH), both gzip -9n.
string(TIMESTAMP FFMPC_PACKAGE_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(${PROJECT_SOURCE_DIR}/cmake/debian/changelog.in ${CMAKE_BINARY_DIR}/debian/changelog
  @ONLY)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/debian/changelog.gz
  COMMAND gzip -9nkf ${CMAKE_BINARY_DIR}/debian/changelog
  DEPENDS ${CMAKE_BINARY_DIR}/debian/changelog
  VERBATIM)
add_custom_target(ffmpc_package_changelog ALL DEPENDS ${CMAKE_BINARY_DIR}/debian/changelog.gz)
install(FILES ${CMAKE_BINARY_DIR}/debian/changelog.gz ${PROJECT_SOURCE_DIR}/cmake/debian/copyright
  DESTINATION ${CMAKE_INSTALL_DOCDIR})

include(CPack)
