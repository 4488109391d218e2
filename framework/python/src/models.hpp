#pragma once
// Python contact models in a session's registry (models.cpp).
#include <fmt/format.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "arrays.hpp"
#include "ffmpc/core/config.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "ffmpc/testing/derivatives.hpp"

namespace ffmpc::python {

// The first exception a Python model raised during a run (raised when the run ends).
struct PythonErrors {
  std::optional<pybind11::error_already_set> python;  // an exception the model raised
  std::string message;                                // or what was wrong with its return value
  [[nodiscard]] bool any() const { return python.has_value() || !message.empty(); }
  // Raises it (with the GIL held), if there is one.
  void raise_if_any();
};

// The errors of the Python models of this process (the models of every session share them): a
// run clears them first and raises the first one when it ends.
[[nodiscard]] PythonErrors& python_model_errors();
// Whether any class was registered by ffmpc.register_contact_model or ffmpc.register_cost.
[[nodiscard]] bool python_models_registered();

// Runs `f` with the GIL held unless a Python model already failed; the first exception is kept in
// `errors` (it cannot unwind through the solver). False when `f` did not complete.
template <class F>
bool guarded_call(PythonErrors& errors, F&& f) {
  const pybind11::gil_scoped_acquire gil;
  if (errors.any()) return false;
  try {
    f();
    return true;
  } catch (pybind11::error_already_set& e) {
    errors.python = std::move(e);
  } catch (const std::exception& e) {
    errors.message = e.what();
  }
  return false;
}

// A registered Python class's factory: `make()` with the GIL held (factories run while it is held,
// by check or a Problem, or released, by a run); what it raises becomes a config error, Python's
// own exceptions named as `what`'s.
template <class Make>
auto python_factory(std::string_view what, Make&& make) -> decltype(make()) {
  const pybind11::gil_scoped_acquire gil;
  try {
    return make();
  } catch (const FrameworkError& e) {
    return std::unexpected(Error(ErrorKind::config, e.what()));
  } catch (pybind11::error_already_set& e) {
    return std::unexpected(Error(ErrorKind::config, fmt::format("{}: {}", what, e.what())));
  }
}

// The Python object of `cls` for the parameters of `table` it declares (cls.parameters: name ->
// default, a float or a list of floats), passed to its constructor as keyword arguments.
[[nodiscard]] pybind11::object instantiate(const pybind11::object& cls, const ConfigView& table);
// `module.qualname (Python)`: how a log names a Python model's class.
[[nodiscard]] std::string python_class_name(const pybind11::handle& cls);
// Whether `cls` overrides `method` of the ffmpc.models class `base`.
[[nodiscard]] bool overrides(const pybind11::object& cls, const char* base, const char* method);

// ffmpc.check_derivatives's result: (passes, the report's text, one dict per block).
[[nodiscard]] pybind11::tuple checker_result(const testing::DerivativeReport& report,
                                             double tolerance);

// The cost term of `instance`, an object of the ffmpc.Cost subclass `cls` (costs.cpp), for a
// problem of `context`.
[[nodiscard]] std::unique_ptr<ocp::Cost> make_python_cost(const pybind11::object& cls,
                                                          pybind11::object instance,
                                                          const ocp::CostContext& context);

}  // namespace ffmpc::python
