# docs/results.md's generated blocks (tables of the experiments) equal what scripts/results.py
# makes of docs/data: a digit typed or left stale by hand fails here.
set(FFMPC_RESULTS_PY ${PROJECT_SOURCE_DIR}/scripts/results.py)
add_test(NAME Docs.ResultsTablesAreGeneratedFromTheData
         COMMAND /usr/bin/python3 ${FFMPC_RESULTS_PY} --check ${PROJECT_SOURCE_DIR}/docs/results.md)
# The check itself can fail: a copy with one digit of a generated block changed is refused.
add_test(NAME Docs.ResultsCheckRefusesAHandEditedTable
         COMMAND sh -c "tmp=$(mktemp) && sed '/<!-- generated:/,/<!-- end generated/ s/| 0\\./| 9./' \"$1\" > \"$tmp\" && ! cmp -s \"$1\" \"$tmp\" && ! /usr/bin/python3 \"$2\" --check \"$tmp\"; rc=$?; rm -f \"$tmp\"; exit $rc"
                 check ${PROJECT_SOURCE_DIR}/docs/results.md ${FFMPC_RESULTS_PY})
# The code the tutorials show from examples/ equals the files (scripts/doc_snippets.py).
add_test(NAME Docs.TutorialCodeIsTheExamplesCode
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/doc_snippets.py --check)
add_test(NAME Docs.TutorialCheckRefusesAnEditedCopy
         COMMAND sh -c "tmp=$(mktemp) && sed '0,/void calc(/ s/void calc(/void kalc(/' \"$1\" > \"$tmp\" && ! cmp -s \"$1\" \"$tmp\" && ! /usr/bin/python3 \"$2\" --check \"$tmp\"; rc=$?; rm -f \"$tmp\"; exit $rc"
                 check ${PROJECT_SOURCE_DIR}/docs/tutorials/cost_term.md ${PROJECT_SOURCE_DIR}/scripts/doc_snippets.py)
# docs/config.md is the output of `ffmpc config-reference` with every in-tree plugin built (the
# target config_reference regenerates it), and lists every key the shipped configs use.
# FFMPC_PLUGIN_PATH is emptied so that only the build tree's plugins are found; without the Bullet
# plugin the reference lacks sim_bullet, so the first check needs it.
if(FFMPC_WITH_BULLET)
add_test(NAME Docs.ConfigReferenceIsCurrent
         COMMAND $<TARGET_FILE:ffmpc> config-reference --check ${PROJECT_SOURCE_DIR}/docs/config.md)
set_tests_properties(Docs.ConfigReferenceIsCurrent PROPERTIES LABELS docs
                     ENVIRONMENT "FFMPC_PLUGIN_PATH=" TIMEOUT 60)
endif()
# The check itself can fail: a copy with one default changed is refused.
add_test(NAME Docs.ConfigReferenceCheckRefusesAStaleCopy
         COMMAND sh -c "tmp=$(mktemp) && sed '0,/| `[0-9]/ s/| `\\([0-9]\\)/| `9\\1/' \"$1\" > \"$tmp\" && ! cmp -s \"$1\" \"$tmp\" && ! \"$2\" config-reference --check \"$tmp\"; rc=$?; rm -f \"$tmp\"; exit $rc"
                 check ${PROJECT_SOURCE_DIR}/docs/config.md $<TARGET_FILE:ffmpc>)
add_test(NAME Docs.ConfigReferenceHasEveryShippedKey
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/config_keys.py
                 ${PROJECT_SOURCE_DIR}/docs/config.md ${PROJECT_SOURCE_DIR}/configs)
# ... and that check can fail: a config with a key nobody declares is refused.
add_test(NAME Docs.ConfigKeysCheckRefusesAnUndeclaredKey
         COMMAND sh -c "dir=$(mktemp -d) && printf '[controller]\\nhorizonn = 3\\n' > \"$dir/x.toml\" && ! /usr/bin/python3 \"$2\" \"$1\" \"$dir\"; rc=$?; rm -rf \"$dir\"; exit $rc"
                 check ${PROJECT_SOURCE_DIR}/docs/config.md ${PROJECT_SOURCE_DIR}/scripts/config_keys.py)
# ... and a config naming a plugin the reference does not list (an example's, in configs/).
add_test(NAME Docs.ConfigKeysCheckRefusesAnUnlistedPlugin
         COMMAND sh -c "dir=$(mktemp -d) && printf '[task]\\nplugin = \"figure_eight\"\\n' > \"$dir/x.toml\" && ! /usr/bin/python3 \"$2\" \"$1\" \"$dir\"; rc=$?; rm -rf \"$dir\"; exit $rc"
                 check ${PROJECT_SOURCE_DIR}/docs/config.md ${PROJECT_SOURCE_DIR}/scripts/config_keys.py)
set_tests_properties(Docs.ConfigReferenceCheckRefusesAStaleCopy
                     Docs.ConfigReferenceHasEveryShippedKey Docs.ConfigKeysCheckRefusesAnUndeclaredKey
                     Docs.ConfigKeysCheckRefusesAnUnlistedPlugin
                     PROPERTIES LABELS docs ENVIRONMENT "FFMPC_PLUGIN_PATH=" TIMEOUT 60)
