# Test plugins for the loader, built into their own folder (never on the default search path,
# never installed). Tests copy them into temporary folders to build search paths.
set(FFMPC_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/tests/plugins CACHE INTERNAL "")
set(test_plugins example twin_a twin_b wrong_abi old_abi old_framework other_isa no_entry unresolved)
set(example_source example.cpp)
set(twin_a_source twin.cpp)
set(twin_b_source twin.cpp)
set(wrong_abi_source wrong_abi.cpp)
set(old_abi_source old_abi.cpp)
set(old_framework_source old_framework.cpp)
set(other_isa_source example.cpp)
set(no_entry_source no_entry.cpp)
set(unresolved_source unresolved.cpp)
foreach(p IN LISTS test_plugins)
  ffmpc_add_plugin(${p} SOURCES ${${p}_source} DEPS ffmpc::plugin
    OUTPUT_DIRECTORY ${FFMPC_TEST_PLUGIN_DIR} NO_INSTALL)
  target_include_directories(ffmpc_plugin_${p} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The example plugin compiled for another instruction set than the framework's (one that every
# x86-64 machine running the tests can still load): the loader must refuse it.
if(FFMPC_ARCH STREQUAL "x86-64")
  target_compile_options(ffmpc_plugin_other_isa PRIVATE -march=x86-64-v2)
else()
  target_compile_options(ffmpc_plugin_other_isa PRIVATE -march=x86-64)
endif()
list(TRANSFORM test_plugins PREPEND ffmpc_plugin_ OUTPUT_VARIABLE test_plugin_targets)
add_custom_target(ffmpc_test_plugins)
add_dependencies(ffmpc_test_plugins ${test_plugin_targets})

# Contact models for the derivative tests: contact_model.hpp's how-to snippet as it stands in the
# header (its lines between the markers, the comment marks removed), examples/hunt_crossley,
# examples/hardening_spring (the tutorial's, its law only) and the same with one wrong analytic
# derivative.
set(contact_model_header ${PROJECT_SOURCE_DIR}/framework/mpc/include/ffmpc/mpc/contact_model.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${contact_model_header})
file(READ ${contact_model_header} header_text)
string(REGEX MATCH "// contact-model-snippet-begin\n(.*)// contact-model-snippet-end" snippet
  "${header_text}")
string(REGEX REPLACE "\n//(   )?" "\n" snippet "\n${CMAKE_MATCH_1}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/spring.cpp CONTENT "${snippet}" @ONLY)
set(contact_model_plugins spring hunt_crossley hardening_spring wrong_hardening_spring)
set(spring_source ${CMAKE_CURRENT_BINARY_DIR}/spring.cpp)
set(hunt_crossley_source ${PROJECT_SOURCE_DIR}/examples/hunt_crossley/hunt_crossley.cpp)
set(hardening_spring_source ${PROJECT_SOURCE_DIR}/examples/hardening_spring/hardening_spring.cpp)
set(wrong_hardening_spring_source wrong_hardening_spring.cpp)
foreach(p IN LISTS contact_model_plugins)
  ffmpc_add_plugin(${p} SOURCES ${${p}_source} DEPS ffmpc::mpc ffmpc::plugin
    OUTPUT_DIRECTORY ${FFMPC_TEST_PLUGIN_DIR} NO_INSTALL)
  add_dependencies(ffmpc_test_plugins ffmpc_plugin_${p})
endforeach()

# The out-of-tree examples of a cost term, a task and a plant, built in tree for the closed-loop
# tests (tests/apps: Cli.APlaneBarrierPluginKeepsTheToolOffAWall, Cli.AFigureEightTask...,
# Cli.ASensorFaultPlant...).
set(plane_barrier_deps ffmpc::ocp)
set(figure_eight_deps ffmpc::mpc)
set(sensor_fault_deps ffmpc::plant)
foreach(p IN ITEMS plane_barrier figure_eight sensor_fault)
  ffmpc_add_plugin(${p} SOURCES ${PROJECT_SOURCE_DIR}/examples/${p}/${p}.cpp
    DEPS ${${p}_deps} ffmpc::plugin OUTPUT_DIRECTORY ${FFMPC_TEST_PLUGIN_DIR} NO_INSTALL)
  add_dependencies(ffmpc_test_plugins ffmpc_plugin_${p})
endforeach()

# A cost term that turns NaN from its K-th calc call on, for the tests of failed solves.
ffmpc_add_plugin(nan_cost SOURCES nan_cost.cpp DEPS ffmpc::ocp ffmpc::plugin
  OUTPUT_DIRECTORY ${FFMPC_TEST_PLUGIN_DIR} NO_INSTALL)
add_dependencies(ffmpc_test_plugins ffmpc_plugin_nan_cost)

# The examples built out of tree against the installed package with their tutorials' commands,
# and run by the installed ffmpc as <example>_check.cmake says (not in the sanitizer build: the
# out-of-tree program is not instrumented).
if(NOT FFMPC_SANITIZE)
  foreach(p IN ITEMS plane_barrier hardening_spring figure_eight sensor_fault)
    add_test(NAME ${p}_out_of_tree
      COMMAND ${CMAKE_COMMAND}
        -DBUILD_DIR=${CMAKE_BINARY_DIR}
        -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/${p}
        -DPLUGIN=${p}
        -DWORK_DIR=${CMAKE_BINARY_DIR}/tests/${p}_out_of_tree
        -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/${p}_check.cmake
        -DCONFIGS=${PROJECT_SOURCE_DIR}/configs
        -DGENERATOR=${CMAKE_GENERATOR}
        -DCXX=${CMAKE_CXX_COMPILER}
        -P ${PROJECT_SOURCE_DIR}/tests/support/out_of_tree_plugin.cmake)
    set_tests_properties(${p}_out_of_tree PROPERTIES TIMEOUT 300 LABELS install)
  endforeach()
endif()
