# A contact model plugin built out of tree against an installed ffmpc, its law only (the
# framework differentiates it numerically): `[controller.contact] model = "hardening_spring"`
# (docs/tutorials/contact_model.md).
#   cmake -S examples/hardening_spring -B build-hs -DCMAKE_PREFIX_PATH=<ffmpc prefix>
#   cmake --build build-hs && cmake --install build-hs --prefix <ffmpc prefix>
#   <ffmpc prefix>/bin/ffmpc study examples/hardening_spring/study_contact.toml --out runs/study_contact
cmake_minimum_required(VERSION 3.25)
project(hardening_spring LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffmpc REQUIRED)
ffmpc_add_plugin(hardening_spring SOURCES hardening_spring.cpp DEPS ffmpc::mpc)
