# Included by tests/support/out_of_tree_plugin.cmake: the example's study (shortened), run by the
# installed ffmpc with the installed plugin; both variants must run to the end (a failed run makes
# the study exit 1).
run(${prefix}/bin/ffmpc study ${SOURCE_DIR}/study_wall.toml --set plant.duration=4.0
  --out ${WORK_DIR}/study)
