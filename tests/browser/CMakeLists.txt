# The viewer's pages in headless chromium (label browser; scripts/bootstrap --with browser
# installs what they need, and they are skipped with a message without it): a 4 s run's replay
# page and a 3-run study's dashboard, each written by `ffmpc view` into a folder of this build
# directory, where the tests keep their screenshots.
if(TARGET ffmpc_plugin_sim_bullet AND TARGET ffmpc)
  function(ffmpc_add_browser_test name script work)
    add_test(NAME ${name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_node_test.sh ${script} $<TARGET_FILE:ffmpc>
                     ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${work}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180)
  endfunction()
  ffmpc_add_browser_test(Browser.ReplayPageDrawsTheLoggedEndEffectorAndMovesThePlotCursors
                         test_replay.js replay)
  ffmpc_add_browser_test(Browser.StudyPageHasOnePointPerRunLinkedToItsReplay test_study.js study)
endif()
