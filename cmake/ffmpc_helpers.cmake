# Helpers shared by the in-tree build and (through ffmpcConfig.cmake) by out-of-tree plugins.

# ffmpc_add_module(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# One framework module = one shared library `ffmpc_<name>`, alias `ffmpc::<name>`, public headers
# under framework/<name>/include/ffmpc/<name>/.
function(ffmpc_add_module name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(ffmpc_${name} SHARED ${A_SOURCES})
  add_library(ffmpc::${name} ALIAS ffmpc_${name})
  target_include_directories(ffmpc_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(ffmpc_${name} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  set_target_properties(ffmpc_${name} PROPERTIES EXPORT_NAME ${name} VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR})
  ffmpc_set_warnings(ffmpc_${name})
  install(TARGETS ffmpc_${name} EXPORT ffmpcTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
