#pragma once
// A solve's report as the bindings return it (ffmpc.Controller, ffmpc.Solver).
#include <pybind11/pybind11.h>

#include "ffmpc/solver/solver.hpp"

namespace ffmpc::python {

// Every field of the report by name.
[[nodiscard]] pybind11::dict report_dict(const solver::SolveReport& r);

}  // namespace ffmpc::python
