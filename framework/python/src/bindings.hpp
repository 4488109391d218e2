#pragma once
// The parts of the _ffmpc extension module, one translation unit each (pybind11 is slow to
// compile: one file per area keeps rebuilds short).
#include <pybind11/pybind11.h>

namespace ffmpc::python {

void bind_multibody(pybind11::module_& m);
void bind_experiment(pybind11::module_& m);
void bind_models(pybind11::module_& m);
void bind_costs(pybind11::module_& m);
void bind_controller(pybind11::module_& m);
void bind_ocp(pybind11::module_& m);  // after bind_controller (Plan)

}  // namespace ffmpc::python
