#include "arrays.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace ffmpc::python {

Eigen::Map<const Eigen::VectorXd> vector_argument(const py::handle& value, const char* name,
                                                  Eigen::Index size, py::object& keep) {
  const auto expected = [&] { return fmt::format("{}: expected {} floats", name, size); };
  if (value.is_none() || py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value)) {
    throw py::value_error(
        fmt::format("{}, got {}", expected(), py::str(value.get_type()).cast<std::string>()));
  }
  // The common case, a float64 C-contiguous array, without PyArray_FromAny's generality.
  Array array = Array::check_(value) ? py::reinterpret_borrow<Array>(value) : Array::ensure(value);
  if (!array) {
    PyErr_Clear();
    throw py::value_error(
        fmt::format("{}, got {}", expected(), py::str(value.get_type()).cast<std::string>()));
  }
  if (array.ndim() != 1 || array.shape(0) != size) {
    std::string shape;
    for (py::ssize_t i = 0; i < array.ndim(); ++i) {
      shape += fmt::format("{}{}", i == 0 ? "" : ", ", array.shape(i));
    }
    throw py::value_error(fmt::format("{} (shape ({},)), got shape ({}{})", expected(), size, shape,
                                      array.ndim() == 1 ? "," : ""));
  }
  const double* data = array.data();
  keep = std::move(array);
  return {data, size};
}

void raise(const Error& error) {
  throw FrameworkError(error.to_string());
}

void raise_all(const std::vector<Error>& errors) {
  std::string message;
  for (const Error& e : errors) message += (message.empty() ? "" : "\n") + e.to_string();
  throw FrameworkError(message);
}

}  // namespace ffmpc::python

namespace ffmpc::python {

py::array_t<double> to_array(const Eigen::VectorXd& value) {
  py::array_t<double> out(value.size());
  std::copy_n(value.data(), value.size(), out.mutable_data());
  return out;
}

py::array_t<double> to_array(const Eigen::MatrixXd& value) {
  py::array_t<double> out({value.rows(), value.cols()});
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      out.mutable_data(), value.rows(), value.cols()) = value;
  return out;
}

}  // namespace ffmpc::python
