# Included by tests/support/out_of_tree_plugin.cmake: the installed `ffmpc check --derivatives` on
# the force-feedback polishing config with the contact model that has its law only (passes with
# the numerical derivatives, and says so), then the example's study, shortened (both variants
# must run to the end: a failed run makes the study exit 1).
set(config ${CONFIGS}/polishing_force_feedback.toml)
execute_process(COMMAND ${prefix}/bin/ffmpc check --derivatives ${config}
    --set "controller.contact.model=\"hardening_spring\""
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "ok   contact model 'hardening_spring': d\\(rate\\)/d\\(velocity\\)"
    OR NOT err MATCHES "is differentiated numerically")
  message(FATAL_ERROR "check --derivatives with hardening_spring (${rc}):\n${out}\n${err}")
endif()
run(${prefix}/bin/ffmpc study ${SOURCE_DIR}/study_contact.toml --set plant.duration=4.0
  --out ${WORK_DIR}/study)
