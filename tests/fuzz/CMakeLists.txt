# Fuzz targets (docs/architecture.md, "Fuzzing"). Each <name>_target.cpp defines
# LLVMFuzzerTestOneInput and links either the in-tree mutation driver (driver.cpp: fuzz_<name>,
# run by CTest under label `fuzz`) or, with FFMPC_FUZZ_AFL in a build configured with afl++'s
# compiler, afl++'s entry (afl_main.cpp; scripts/fuzz-afl). CTest runs each
# target's corpus (corpus/<name>/) and then mutates it for FFMPC_FUZZ_SECONDS (by default only in
# the sanitizer build, where the three targets stay within 60 s together).
set(FFMPC_DDS_TEST_ENV
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml")
if(FFMPC_SANITIZE)
  set(FFMPC_FUZZ_DEFAULT_SECONDS 16)
else()
  set(FFMPC_FUZZ_DEFAULT_SECONDS 0)
endif()
set(FFMPC_FUZZ_SECONDS ${FFMPC_FUZZ_DEFAULT_SECONDS} CACHE STRING
  "Seconds each fuzz test mutates its corpus after running it (0: the corpus only)")
option(FFMPC_FUZZ_AFL "Build the fuzz targets for afl++ (configure with CXX=afl-g++-fast)" OFF)

# ffmpc_add_fuzz_target(<name> DEPS ... [DEFINITIONS ...] [NEEDS <targets built first>]
#                       [SEEDS <folders of seeds besides corpus/<name>/>])
function(ffmpc_add_fuzz_target name)
  cmake_parse_arguments(A "" "" "DEPS;DEFINITIONS;NEEDS;SEEDS" ${ARGN})
  set(target fuzz_${name})
  if(FFMPC_FUZZ_AFL)
    add_executable(${target} afl_main.cpp ${name}_target.cpp)
    if(CMAKE_CXX_COMPILER MATCHES "-fast")
      target_compile_definitions(${target} PRIVATE FFMPC_FUZZ_AFL_PERSISTENT)
    endif()
  else()
    add_executable(${target} driver.cpp ${name}_target.cpp)
  endif()
  target_link_libraries(${target} PRIVATE ${A_DEPS})
  target_compile_definitions(${target} PRIVATE ${A_DEFINITIONS})
  if(A_NEEDS)
    add_dependencies(${target} ${A_NEEDS})
  endif()
  ffmpc_set_warnings(${target})
  if(FFMPC_FUZZ_AFL)
    return()
  endif()
  set(corpus ${A_SEEDS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(FFMPC_FUZZ_SECONDS GREATER 0)
    set(mutate --seconds ${FFMPC_FUZZ_SECONDS} --seed 1
      --dict ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
  endif()
  add_test(NAME Fuzz.${name}
    COMMAND ${target} ${mutate} --artifacts ${CMAKE_CURRENT_BINARY_DIR} ${corpus}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 120
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;${FFMPC_DDS_TEST_ENV}")
endfunction()

# The config target checks configs against every plugin of plugins/ (a plugin is named after its
# folder), as ffmpc check in this build tree does.
set(FFMPC_FUZZ_CONFIG_PLUGINS)
file(GLOB FFMPC_FUZZ_PLUGIN_DIRS LIST_DIRECTORIES true RELATIVE ${PROJECT_SOURCE_DIR}/plugins
  ${PROJECT_SOURCE_DIR}/plugins/*)
foreach(p IN LISTS FFMPC_FUZZ_PLUGIN_DIRS)
  if(TARGET ffmpc_plugin_${p})
    list(APPEND FFMPC_FUZZ_CONFIG_PLUGINS ffmpc_plugin_${p})
  endif()
endforeach()
ffmpc_add_fuzz_target(config
  DEPS ffmpc_commands
  DEFINITIONS FFMPC_FUZZ_CONFIG="${PROJECT_SOURCE_DIR}/configs/fuzz.toml"
  NEEDS ${FFMPC_FUZZ_CONFIG_PLUGINS}
  SEEDS ${PROJECT_SOURCE_DIR}/configs)
ffmpc_add_fuzz_target(urdf
  DEPS ffmpc::multibody fmt::fmt
  DEFINITIONS FFMPC_FUZZ_URDF="${PROJECT_SOURCE_DIR}/robots/iiwa14_ft_shell.urdf"
  SEEDS ${PROJECT_SOURCE_DIR}/robots)
if(FFMPC_WITH_DDS)
  ffmpc_add_fuzz_target(dds DEPS ffmpc::transport)
  # Writes seeds of the dds target from a running split experiment (docs/architecture.md, "Fuzzing").
  add_executable(fuzz_record_dds record_dds.cpp)
  target_link_libraries(fuzz_record_dds PRIVATE ffmpc::transport fmt::fmt)
  ffmpc_set_warnings(fuzz_record_dds)
endif()
