# The warnings of ffmpc's code; errors only where FFMPC_WARNINGS_AS_ERRORS is set (ffmpc's own
# build sets it, an out-of-tree plugin does not get -Werror from the installed package).
function(ffmpc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<BOOL:${FFMPC_WARNINGS_AS_ERRORS}>:-Werror>
    # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC PR 105329).
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
    # ... and -Wmaybe-uninitialized inside its own AVX-512 intrinsics as Eigen uses them with
    # -march=native (`__m256d __Y = __Y;` in avxintrin.h, fixed in GCC 13).
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized>)
endfunction()

# ffmpc_add_plugin(<name> SOURCES ... [DEPS ...] [OUTPUT_DIRECTORY dir] [NO_INSTALL])
# Builds a plugin shared object `ffmpc_plugin_<name>.so`. A plugin's name is its folder's name; it
# links against the framework's public targets only (at least ffmpc::plugin). Used in tree and,
# installed, by out-of-tree plugins after find_package(ffmpc). NO_INSTALL: test plugins.
function(ffmpc_add_plugin name)
  cmake_parse_arguments(A "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES;DEPS" ${ARGN})
  set(target ffmpc_plugin_${name})
  add_library(${target} MODULE ${A_SOURCES})
  target_link_libraries(${target} PRIVATE ${A_DEPS})
  ffmpc_set_warnings(${target})
  target_compile_definitions(${target} PRIVATE FFMPC_PLUGIN_NAME="${name}")
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ffmpc_plugin_${name}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(A_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${A_OUTPUT_DIRECTORY})
  elseif(DEFINED FFMPC_PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FFMPC_PLUGIN_OUTPUT_DIRECTORY})
  endif()
  if(NOT A_NO_INSTALL)
    # In tree and out of tree alike, plugins install to <prefix>/lib/ffmpc/plugins, where an
    # ffmpc installed in the same prefix finds them (elsewhere: add the folder to
    # FFMPC_PLUGIN_PATH). They find the framework libraries two folders up.
    include(GNUInstallDirs)
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/ffmpc/plugins)
  endif()
endfunction()
