ffmpc_add_test(test_core_error SOURCES test_error.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_config SOURCES test_config.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_json SOURCES test_json.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_atomic_file SOURCES test_atomic_file.cpp DEPS ffmpc::core)
ffmpc_add_test(test_core_parameters SOURCES test_parameters.cpp DEPS ffmpc::core)

# No C++ source assembles JSON by hand (scripts/check_no_json_by_hand); and the check can fail:
# each line of data/json_by_hand.txt, the idioms of the hand-written writers nlohmann-json
# replaced, is refused alone in a source file.
set(FFMPC_JSON_CHECK ${PROJECT_SOURCE_DIR}/scripts/check_no_json_by_hand)
add_test(NAME Json.NoJsonIsAssembledByHand COMMAND ${FFMPC_JSON_CHECK} ${PROJECT_SOURCE_DIR})
add_test(NAME Json.HandJsonCheckRefusesEachHandWrittenIdiom
         COMMAND sh -c "d=$(mktemp -d) && mkdir -p \"$d/apps\" && rc=0 && while IFS= read -r line; do printf '%s\\n' \"$line\" > \"$d/apps/writer.cpp\"; if \"$1\" \"$d\" >/dev/null 2>&1; then echo \"not refused: $line\"; rc=1; fi; done < \"$2\"; rm -rf \"$d\"; exit $rc"
                 check ${FFMPC_JSON_CHECK} ${CMAKE_CURRENT_SOURCE_DIR}/data/json_by_hand.txt)
set_tests_properties(Json.NoJsonIsAssembledByHand Json.HandJsonCheckRefusesEachHandWrittenIdiom
                     PROPERTIES TIMEOUT 60)
