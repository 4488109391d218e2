# The DDS transport: RAII wrappers of the Cyclone DDS C API, the wire types of interfaces/ffmpc.idl
# and the plant-side and controller-side nodes. Built only with FFMPC_WITH_DDS.
find_package(CycloneDDS REQUIRED)
# Reads the identity files of transport.security to check them at load (security.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# idlc writes ffmpc.h/ffmpc.c into this folder's build directory; the generated C types stay
# private to the library (the public headers expose C++ mirrors with Eigen vectors).
idlc_generate(TARGET ffmpc_wire FILES ${PROJECT_SOURCE_DIR}/interfaces/ffmpc.idl)

ffmpc_add_module(transport
  SOURCES
    src/affinity.cpp
    src/dds.cpp
    src/qos.cpp
    src/settings.cpp
    src/messages.cpp
    src/channel.cpp
    src/validation.cpp
    src/watchdog.cpp
    src/deadline.cpp
    src/peer_monitor.cpp
    src/writer_gate.cpp
    src/heartbeat.cpp
    src/notice.cpp
    src/security.cpp
    src/plant_node.cpp
    src/controller_node.cpp
  DEPS ffmpc::core Eigen3::Eigen CycloneDDS::ddsc
  PRIVATE_DEPS ffmpc_wire fmt::fmt OpenSSL::Crypto)
# Generated C code is not ours: compile it without our warning flags.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/ffmpc.c PROPERTIES COMPILE_OPTIONS -w)

# Cyclone's DDS Security plugins (transport.security): Debian installs them outside the loader's
# search path, so the nodes load them by their full path (security.hpp).
find_file(FFMPC_DDS_SECURITY_AUTH libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
        /usr/local/lib /usr/lib
  DOC "Cyclone DDS's authentication plugin (transport.security)")
if(FFMPC_DDS_SECURITY_AUTH)
  get_filename_component(FFMPC_DDS_SECURITY_DIR "${FFMPC_DDS_SECURITY_AUTH}" DIRECTORY)
else()
  set(FFMPC_DDS_SECURITY_DIR "")
  message(STATUS "Cyclone DDS Security plugins not found: transport.security will be refused")
endif()
set_source_files_properties(src/security.cpp PROPERTIES
  COMPILE_DEFINITIONS "FFMPC_DDS_SECURITY_DIR=\"${FFMPC_DDS_SECURITY_DIR}\"")
