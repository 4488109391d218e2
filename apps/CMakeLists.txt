# The `ffmpc` command: one file per subcommand under apps/ffmpc/, each registering itself (see
# apps/ffmpc/commands.hpp). New files are picked up without editing this list.
find_package(CLI11 REQUIRED)

# The split closed loop of `ffmpc plant` / `ffmpc controller` (apps/split), a library of its own
# so that tests link it too.
if(FFMPC_WITH_DDS)
  add_library(ffmpc_split STATIC split/split_loop.cpp)
  target_include_directories(ffmpc_split PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/split)
  target_link_libraries(ffmpc_split PUBLIC ffmpc::experiment ffmpc::transport PRIVATE fmt::fmt)
  ffmpc_set_warnings(ffmpc_split)
endif()

file(GLOB FFMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffmpc/*.cpp)
add_executable(ffmpc ${FFMPC_APP_SOURCES})
# The command links every framework module that exists.
foreach(module core plugin multibody ocp solver plant mpc experiment transport)
  if(TARGET ffmpc_${module})
    target_link_libraries(ffmpc PRIVATE ffmpc::${module})
  endif()
endforeach()
target_link_libraries(ffmpc PRIVATE CLI11::CLI11)
if(TARGET ffmpc_split)
  target_link_libraries(ffmpc PRIVATE ffmpc_split)
endif()
ffmpc_set_warnings(ffmpc)
install(TARGETS ffmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
