#include "arrays.hpp"

#include <fmt/format.h>

namespace ffmpc::python {

Eigen::Map<const Eigen::VectorXd> vector_argument(const py::handle& value, const char* name,
                                                  Eigen::Index size, Array& keep) {
  const auto expected = [&] { return fmt::format("{}: expected {} floats", name, size); };
  if (value.is_none() || py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value)) {
    throw py::value_error(
        fmt::format("{}, got {}", expected(), py::str(value.get_type()).cast<std::string>()));
  }
  keep = Array::ensure(value);
  if (!keep) {
    PyErr_Clear();
    throw py::value_error(
        fmt::format("{}, got {}", expected(), py::str(value.get_type()).cast<std::string>()));
  }
  if (keep.ndim() != 1 || keep.shape(0) != size) {
    std::string shape;
    for (py::ssize_t i = 0; i < keep.ndim(); ++i) {
      shape += fmt::format("{}{}", i == 0 ? "" : ", ", keep.shape(i));
    }
    throw py::value_error(fmt::format("{} (shape ({},)), got shape ({}{})", expected(), size, shape,
                                      keep.ndim() == 1 ? "," : ""));
  }
  return {keep.data(), size};
}

void raise(const Error& error) {
  throw FrameworkError(error.to_string());
}

}  // namespace ffmpc::python
