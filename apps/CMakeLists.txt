# The `ffmpc` command: one file per subcommand under apps/ffmpc/, each registering itself (see
# apps/ffmpc/commands.hpp). New files are picked up without editing this list.
find_package(CLI11 REQUIRED)

file(GLOB FFMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/*.cpp)
add_executable(ffmpc ${FFMPC_APP_SOURCES})
# The command links every framework module that exists.
foreach(module core plugin multibody ocp solver plant mpc experiment transport split testing)
  if(TARGET ffmpc_${module})
    target_link_libraries(ffmpc PRIVATE ffmpc::${module})
  endif()
endforeach()
target_link_libraries(ffmpc PRIVATE CLI11::CLI11)
ffmpc_set_warnings(ffmpc)
install(TARGETS ffmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
