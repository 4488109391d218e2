# A contact model plugin built out of tree against an installed ffmpc: the nonlinear
# Hunt-Crossley model, selectable with `[controller.contact] model = "hunt_crossley"`.
#   cmake -S examples/hunt_crossley -B build-hc -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-hc && cmake --install build-hc --prefix <ffmpc prefix>
# hunt_crossley_check <iiwa urdf> <plugin folder>... checks its derivatives inside force_feedback.
cmake_minimum_required(VERSION 3.25)
project(hunt_crossley LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
# The installed targets carry ffmpc's instruction-set flag (-march=native by default), so the
# plugin's Eigen types have the same layout as the framework's.
ffmpc_add_plugin(hunt_crossley SOURCES hunt_crossley.cpp DEPS ffmpc::mpc)

add_executable(hunt_crossley_check hunt_crossley_check.cpp)
target_link_libraries(hunt_crossley_check PRIVATE ffmpc::mpc ffmpc::plugin ffmpc::multibody)
