// Contact models written in Python (ffmpc.ContactModel, framework/python/ffmpc/models.py): an
// adapter that calls the Python object's calc (and calc_diff when the class defines one; otherwise
// the framework differentiates calc numerically) with the GIL held for each call, and the factory
// that makes one from [controller.contact] for the registry of ffmpc.run / ffmpc.check.
// A Python exception inside a solve cannot unwind through the solver: the law is NaN from then on
// (the solve fails, the controller keeps its last good plan or holds), and the exception is raised
// when the run ends.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "commands.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/testing/derivatives.hpp"
#include "models.hpp"

namespace ffmpc::python {
namespace {

class PythonContactModel : public mpc::ContactModel {
 public:
  PythonContactModel(const ocp::ContactFrame& contact, py::object instance, std::string name)
      : ContactModel(contact),
        instance_(std::move(instance)),
        name_(std::move(name)),
        errors_(&python_model_errors()) {}
  ~PythonContactModel() override {
    const py::gil_scoped_acquire gil;
    instance_ = py::object();
  }
  PythonContactModel(const PythonContactModel&) = delete;
  PythonContactModel& operator=(const PythonContactModel&) = delete;

  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
                const Eigen::Vector3d& lambda) const override {
    const bool ok = call([&] {
      const py::object rate = instance_.attr("calc")(kinematics.deflection, kinematics.velocity,
                                                     kinematics.acceleration, lambda);
      data.law.rate = three(rate, "calc");
    });
    if (!ok) data.law.rate.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  [[nodiscard]] std::string differentiated_name() const override { return name_; }

 protected:
  template <class F>
  bool call(F&& f) const {
    return guarded_call(*errors_, std::forward<F>(f));
  }
  // calc's return value: three floats, else an error naming the method.
  static Eigen::Vector3d three(const py::handle& value, const char* method) {
    py::object keep;
    return vector_argument(value, fmt::format("{}() of a Python contact model", method).c_str(), 3,
                           keep);
  }
  py::object instance_;
  std::string name_;  // the class's, for the numerical derivatives' notice
  PythonErrors* errors_;
};

// The same with the class's own calc_diff: (∂λ̇/∂Δp, ∂λ̇/∂ṗ, ∂λ̇/∂p̈, ∂λ̇/∂λ), each 3 x 3.
class PythonContactModelWithDerivatives final : public PythonContactModel {
 public:
  using PythonContactModel::PythonContactModel;
  void calc_law_diff(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
                     const Eigen::Vector3d& lambda) const override {
    const bool ok = call([&] {
      const py::tuple d = instance_.attr("calc_diff")(kinematics.deflection, kinematics.velocity,
                                                      kinematics.acceleration, lambda);
      if (d.size() != 4) throw py::value_error("calc_diff() must return four 3 x 3 matrices");
      data.law.drate_ddeflection = d[0].cast<Eigen::Matrix3d>();
      data.law.drate_dvelocity = d[1].cast<Eigen::Matrix3d>();
      data.law.drate_dacceleration = d[2].cast<Eigen::Matrix3d>();
      data.law.drate_dlambda = d[3].cast<Eigen::Matrix3d>();
    });
    if (ok) return;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    data.law.drate_ddeflection.setConstant(nan);
    data.law.drate_dvelocity.setConstant(nan);
    data.law.drate_dacceleration.setConstant(nan);
    data.law.drate_dlambda.setConstant(nan);
  }
};

// The adapter of an instance of `cls`: with the class's calc_diff when it defines one.
std::unique_ptr<mpc::ContactModel> wrap(const py::object& cls, const ocp::ContactFrame& contact,
                                        py::object instance) {
  if (overrides(cls, "ContactModel", "calc_diff")) {
    return std::make_unique<PythonContactModelWithDerivatives>(contact, std::move(instance),
                                                               python_class_name(cls));
  }
  return std::make_unique<PythonContactModel>(contact, std::move(instance), python_class_name(cls));
}

py::dict registered(const py::module_& m) {
  return m.attr("_python_contact_models").cast<py::dict>();
}

}  // namespace

py::object instantiate(const py::object& cls, const ConfigView& table) {
  py::dict kwargs;
  for (const auto& [key, fallback] : cls.attr("parameters").cast<py::dict>()) {
    const auto name = key.cast<std::string>();
    if (py::isinstance<py::float_>(fallback) || py::isinstance<py::int_>(fallback)) {
      kwargs[key] = value_or_raise(table.get_double(name, fallback.cast<double>()));
    } else {
      kwargs[key] = value_or_raise(table.get_doubles(name, fallback.cast<std::vector<double>>()));
    }
  }
  return cls(**kwargs);
}

std::string python_class_name(const py::handle& cls) {
  return fmt::format("{}.{} (Python)", cls.attr("__module__").cast<std::string>(),
                     cls.attr("__qualname__").cast<std::string>());
}

bool overrides(const py::object& cls, const char* base, const char* method) {
  const py::object b = py::module_::import("ffmpc.models").attr(base);
  return !cls.attr(method).is(b.attr(method));
}

py::tuple checker_result(const testing::DerivativeReport& report, double tolerance) {
  py::list blocks;
  for (const testing::BlockError& b : report.blocks()) {
    py::dict row;
    row["block"] = b.block;
    row["error"] = b.error;
    row["entry"] = py::make_tuple(b.row, b.col);
    row["analytic"] = b.analytic;
    row["numeric"] = b.numeric;
    blocks.append(row);
  }
  return py::make_tuple(report.passes(tolerance), report.to_string(tolerance), blocks);
}

void PythonErrors::raise_if_any() {
  if (python) {
    py::error_already_set e = std::move(*python);
    python.reset();
    throw std::move(e);
  }
  if (!message.empty()) throw py::value_error(message);
}

PythonErrors& python_model_errors() {
  static PythonErrors* errors = new PythonErrors();  // never destroyed: it may hold a Python object
  return *errors;
}

bool python_models_registered() {
  const py::gil_scoped_acquire gil;
  const py::module_ m = py::module_::import("ffmpc._ffmpc");
  return !registered(m).empty() || !m.attr("_python_costs").cast<py::dict>().empty();
}

namespace {

// Every class of ffmpc.register_contact_model under its name, in each session's registry (a
// built-in registration of the command's session code: ffmpc.run, check, study, Controller).
void add_python_models(plugin::Registry& registry) {
  const py::gil_scoped_acquire gil;
  const py::dict models = registered(py::module_::import("ffmpc._ffmpc"));
  for (const auto& [name, cls] : models) {
    registry.add<mpc::ContactModel>(
        name.cast<std::string>(),
        [cls = std::make_shared<py::object>(py::reinterpret_borrow<py::object>(cls))](
            const mpc::ContactModelContext& context,
            const ConfigView& table) -> Result<std::unique_ptr<mpc::ContactModel>> {
          return python_factory("a Python contact model",
                                [&]() -> Result<std::unique_ptr<mpc::ContactModel>> {
                                  return wrap(*cls, context.contact, instantiate(*cls, table));
                                });
        });
  }
}

}  // namespace

void bind_models(py::module_& m) {
  m.attr("_python_contact_models") = py::dict();
  static const app::BuiltinsRegistration registration{add_python_models};
  m.def(
      "_check_contact_model",
      [](const py::object& cls, const py::dict& parameters, const std::string& axes, int points,
         std::uint64_t seed, double tolerance) {
        ocp::ContactFrame contact;
        contact.naxes = axes == "xyz" ? 3 : 1;
        contact.axes = axes == "xyz" ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{2, 0, 0};
        PythonErrors& errors = python_model_errors();
        errors = PythonErrors{};
        const std::unique_ptr<mpc::ContactModel> model = wrap(cls, contact, cls(**parameters));
        // About a contact pressed 2 cm deep, moving and accelerating a little.
        mpc::ContactKinematics center;
        center.deflection = Eigen::Vector3d(0.0, 0.0, -0.02);
        const auto sample = testing::random_contact_points(
            model->dim(), center, Eigen::Vector3d(0.01, 0.1, 1.0), 50.0, points, seed);
        const testing::DerivativeReport report = testing::check_contact_model(*model, sample);
        errors.raise_if_any();
        return checker_result(report, tolerance);
      },
      py::arg("cls"), py::arg("parameters"), py::arg("axes"), py::arg("points"), py::arg("seed"),
      py::arg("tolerance"));
}

}  // namespace ffmpc::python
