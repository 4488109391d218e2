#pragma once
// NumPy arguments of the bindings: float64 arrays of a given shape, taken without a copy when
// they already are float64 and C-contiguous (else converted once), and a ValueError naming the
// argument and the expected shape otherwise, never a crash or a silent resize.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

#include "ffmpc/core/error.hpp"

namespace ffmpc::python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A vector of `size` floats: `name` is the argument's name for the error; `keep` holds the
// converted array for as long as the returned map is used.
Eigen::Map<const Eigen::VectorXd> vector_argument(const py::handle& value, const char* name,
                                                  Eigen::Index size, py::object& keep);

// New NumPy arrays holding a copy of `value` (C order).
py::array_t<double> to_array(const Eigen::VectorXd& value);
py::array_t<double> to_array(const Eigen::MatrixXd& value);

// Raised for errors of the framework (a broken URDF, a config error): ffmpc.Error, a ValueError.
struct FrameworkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] void raise(const Error& error);
// Every error of a config, one a line, as `ffmpc check` prints them.
[[noreturn]] void raise_all(const std::vector<Error>& errors);

template <class T>
T value_or_raise(Result<T> result) {
  if (!result) raise(result.error());
  return std::move(*result);
}

}  // namespace ffmpc::python
