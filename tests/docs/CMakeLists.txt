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
