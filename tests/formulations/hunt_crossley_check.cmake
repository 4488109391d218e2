# Included by tests/support/out_of_tree_plugin.cmake: the installed `ffmpc check --derivatives` on
# the force-feedback config (CONFIG) with the Hunt-Crossley model.
if(NOT EXISTS ${plugins}/ffmpc_plugin_force_feedback.so)
  message(FATAL_ERROR "not installed: ${plugins}/ffmpc_plugin_force_feedback.so")
endif()
# (The config's force cost is 1D: the 3D model is checked in tree, test_mpc_contact_model.)
run(${prefix}/bin/ffmpc check --derivatives ${CONFIG} --set controller.contact.model=hunt_crossley
  --set "controller.contact.stiffness=[4500.0]" --set "controller.contact.damping=[9000.0]")
