# A contact model plugin built out of tree against an installed ffmpc: the nonlinear
# Hunt-Crossley model, selectable with `[controller.contact] model = "hunt_crossley"`.
#   cmake -S examples/hunt_crossley -B build-hc -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-hc && cmake --install build-hc --prefix <ffmpc prefix>
# Its derivatives, checked inside the force_feedback formulation of a config that uses it:
#   <ffmpc prefix>/bin/ffmpc check --derivatives configs/polishing_force_feedback.toml \
#     --set controller.contact.model=hunt_crossley
cmake_minimum_required(VERSION 3.25)
project(hunt_crossley LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
# The installed targets carry ffmpc's instruction set (its FFMPC_ARCH), so the plugin's Eigen
# types have the same layout as the framework's.
ffmpc_add_plugin(hunt_crossley SOURCES hunt_crossley.cpp DEPS ffmpc::mpc)
