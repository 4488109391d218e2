// The compiled part of the `ffmpc` Python package (framework/python/ffmpc/__init__.py re-exports
// it): docs/python.md.
#include <pybind11/pybind11.h>

#include "arrays.hpp"
#include "bindings.hpp"

PYBIND11_MODULE(_ffmpc, m) {
  namespace py = pybind11;
  m.doc() = "ffmpc: force-feedback model-predictive control";
  m.attr("__version__") = FFMPC_VERSION;
  // Framework errors (a broken URDF, a config error) are ffmpc.Error, a ValueError whose message
  // names the file, line or key.
  py::register_exception<ffmpc::python::FrameworkError>(m, "Error", PyExc_ValueError);
  ffmpc::python::bind_multibody(m);
  ffmpc::python::bind_experiment(m);
  ffmpc::python::bind_models(m);
  ffmpc::python::bind_costs(m);
  ffmpc::python::bind_controller(m);
  ffmpc::python::bind_ocp(m);
  // The cost of a call through pybind11 alone, for bench/python_calls.py.
  m.def("_noop", [] {});
}
