# The reference robot driver in C: the smallest plant that follows docs/protocol.md, built from
# interfaces/ffmpc.idl with Cyclone DDS's idlc and nothing of ffmpc. Standalone:
#   cmake -S examples/driver_c -B build-driver && cmake --build build-driver
# Inside the ffmpc build it is the target `driver_c` (tests/dds_loop drives it).
cmake_minimum_required(VERSION 3.25)
project(ffmpc_driver_c LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)

find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET driver_c_wire FILES ${CMAKE_CURRENT_SOURCE_DIR}/../../interfaces/ffmpc.idl)

add_executable(driver_c driver_c.c)
target_link_libraries(driver_c PRIVATE driver_c_wire CycloneDDS::ddsc m)
target_compile_options(driver_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
# Generated code is Cyclone's, not ours: compile it without our warning flags.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/ffmpc.c PROPERTIES COMPILE_OPTIONS -w)
