#pragma once
// Python contact models in a session's registry (models.cpp).
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>

#include "ffmpc/plugin/registry.hpp"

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
// Whether any class was registered by ffmpc.register_contact_model.
[[nodiscard]] bool python_models_registered();

}  // namespace ffmpc::python
