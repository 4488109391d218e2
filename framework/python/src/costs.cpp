// Cost terms written in Python (ffmpc.Cost, framework/python/ffmpc/models.py): an adapter that
// calls the Python object's calc (and calc_diff when the class defines one; otherwise the
// framework differentiates calc numerically, ocp::Cost's default) with the GIL held for each
// call, and the factory that makes one from a [[cost]] table for the registry of ffmpc.run,
// ffmpc.Problem and the rest. As for a Python contact model (models.cpp), an exception inside a
// solve makes the residual NaN from then on and is raised when the run or the solve ends.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "commands.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "models.hpp"

namespace ffmpc::python {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A Python object shared by a term and its copies (one per node), released with the GIL held
// (the last copy may go while it is released).
using SharedObject = std::shared_ptr<const py::object>;
SharedObject share(py::object object) {
  return {new py::object(std::move(object)), [](const py::object* o) {
            const py::gil_scoped_acquire gil;
            delete o;
          }};
}

ocp::Signal signal_named(const std::string& name, const std::string& who) {
  for (std::size_t i = 0; i < ocp::kSignalCount; ++i) {
    const auto s = static_cast<ocp::Signal>(i);
    if (name == ocp::to_string(s)) return s;
  }
  throw py::value_error(fmt::format(
      "{}: no signal '{}' (the signals: q, v, tau, lambda, lambda_rate, w)", who, name));
}

class PythonCost final : public ocp::Cost {
 public:
  PythonCost(SharedObject instance, std::string name, std::vector<ocp::Signal> signals, int nr,
             int reference_size, bool with_derivatives)
      : Cost(nr, reference_size),
        instance_(std::move(instance)),
        name_(std::move(name)),
        signals_(std::move(signals)),
        with_derivatives_(with_derivatives),
        errors_(&python_model_errors()) {}

  [[nodiscard]] Status check(const ocp::SignalLayout& layout) const override {
    for (const ocp::Signal s : signals_) FFMPC_TRY(ocp::require_signal(layout, s, name_));
    return {};
  }

  void calc(ocp::CostData& data, const ocp::Signals& signals) const override {
    const bool ok = guarded_call(*errors_, [&] {
      const py::object r = instance_->attr("calc")(arguments(signals), to_array(reference()));
      py::object keep;
      data.r = vector_argument(r, fmt::format("calc() of {}", name_).c_str(), nr(), keep);
    });
    if (!ok) data.r.setConstant(nan);
  }

  void calc_diff(ocp::CostData& data, const ocp::Signals& signals) const override {
    if (!with_derivatives_) {
      Cost::calc_diff(data, signals);
      return;
    }
    // {signal: dr/d(signal)}, each nr x dim(signal), chained through the signals' Jacobians.
    const bool ok = guarded_call(*errors_, [&] {
      const py::dict d = instance_->attr("calc_diff")(arguments(signals), to_array(reference()));
      data.R.setZero();
      for (const auto& [key, value] : d) {
        const auto name = key.cast<std::string>();
        const ocp::Signal s = signal_named(name, fmt::format("calc_diff() of {}", name_));
        if (std::ranges::find(signals_, s) == signals_.end()) {
          throw py::value_error(
              fmt::format("calc_diff() of {}: '{}' is not in its signals", name_, name));
        }
        const auto dr_ds = value.cast<Eigen::MatrixXd>();
        if (dr_ds.rows() != nr() || dr_ds.cols() != signals.dim(s)) {
          throw py::value_error(
              fmt::format("calc_diff() of {}: d r / d {} must be {} x {}, got {} x {}", name_, name,
                          nr(), signals.dim(s), dr_ds.rows(), dr_ds.cols()));
        }
        signals.chain(s, dr_ds, data.R);
      }
    });
    if (!ok) data.R.setConstant(nan);
    data.col_begin = 0;
    data.col_end = static_cast<int>(data.R.cols());
  }

  [[nodiscard]] std::unique_ptr<Cost> clone() const override {
    return std::make_unique<PythonCost>(*this);
  }
  [[nodiscard]] std::string differentiated_name() const override { return name_; }

 private:
  // The signals it declared, by name, as new arrays.
  [[nodiscard]] py::dict arguments(const ocp::Signals& signals) const {
    py::dict out;
    for (const ocp::Signal s : signals_) out[ocp::to_string(s)] = to_array(signals.value(s));
    return out;
  }

  SharedObject instance_;
  std::string name_;
  std::vector<ocp::Signal> signals_;
  bool with_derivatives_;
  PythonErrors* errors_;
};

py::dict registered_costs() {
  return py::module_::import("ffmpc._ffmpc").attr("_python_costs").cast<py::dict>();
}

// Every class of ffmpc.register_cost under its name, in each session's registry.
void add_python_costs(plugin::Registry& registry) {
  const py::gil_scoped_acquire gil;
  for (const auto& [name, cls] : registered_costs()) {
    registry.add<ocp::Cost>(
        name.cast<std::string>(),
        [cls = share(py::reinterpret_borrow<py::object>(cls))](
            const ConfigView& table,
            const ocp::CostContext& context) -> Result<std::unique_ptr<ocp::Cost>> {
          return python_factory("a Python cost term", [&]() -> Result<std::unique_ptr<ocp::Cost>> {
            return make_python_cost(*cls, instantiate(*cls, table), context);
          });
        });
  }
}

}  // namespace

std::unique_ptr<ocp::Cost> make_python_cost(const py::object& cls, py::object instance,
                                            const ocp::CostContext& context) {
  const std::string name = python_class_name(cls);
  std::vector<ocp::Signal> signals;
  for (const py::handle s : cls.attr("signals")) {
    signals.push_back(signal_named(s.cast<std::string>(), name + ".signals"));
    // Before shape(), which would see the signal's size as 0.
    if (auto ok = ocp::require_signal(context.layout, signals.back(), name); !ok) {
      raise(ok.error());
    }
  }
  py::dict dims;
  for (std::size_t i = 0; i < ocp::kSignalCount; ++i) {
    const auto s = static_cast<ocp::Signal>(i);
    dims[ocp::to_string(s)] = context.layout.has(s) ? context.layout[s].dim : 0;
  }
  const py::tuple shape = instance.attr("shape")(dims, to_array(context.q0));
  if (shape.size() != 2) throw py::value_error(name + ".shape() must return (nr, reference)");
  const int nr = shape[0].cast<int>();
  if (nr < 1) throw py::value_error(fmt::format("{}.shape(): nr must be >= 1, got {}", name, nr));
  Eigen::VectorXd reference;
  if (!shape[1].is_none()) reference = shape[1].cast<Eigen::VectorXd>();
  auto cost = std::make_unique<PythonCost>(share(std::move(instance)), name, std::move(signals), nr,
                                           static_cast<int>(reference.size()),
                                           overrides(cls, "Cost", "calc_diff"));
  if (reference.size() > 0) cost->set_reference(reference);
  return cost;
}

void bind_costs(py::module_& m) {
  m.attr("_python_costs") = py::dict();
  static const app::BuiltinsRegistration registration{add_python_costs};
}

}  // namespace ffmpc::python
