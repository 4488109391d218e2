# Each plugin folder builds one shared object named after the folder.
set(FFMPC_PLUGINS classical torque_feedback force_feedback tasks)
if(FFMPC_WITH_BULLET)
  list(APPEND FFMPC_PLUGINS sim_bullet)
endif()
foreach(plugin IN LISTS FFMPC_PLUGINS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${plugin}/CMakeLists.txt)
    add_subdirectory(${plugin})
  endif()
endforeach()
# apps/ builds docs/config.md with every one of them.
set(FFMPC_PLUGINS ${FFMPC_PLUGINS} PARENT_SCOPE)
