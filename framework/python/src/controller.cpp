// ffmpc.Controller: the MPC controller of a config (mpc::build_controller, the same registry and
// checks as ffmpc.run), driven from Python as the closed loop drives it: start() the offline solve,
// observe() each measurement, plan(t) the warm-started re-solve (the solver's iterate shifted by
// one node, then solve), command() the torque; the plan in force (xs, us, K) and each solve's
// report. plan() and start() release the GIL; plan()'s report also gives the wall time of the C++
// Controller::plan call (time_plan), so that the binding's own price can be told apart.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "commands.hpp"
#include "ffmpc/mpc/build_controller.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "models.hpp"
#include "solver.hpp"

namespace ffmpc::python {

py::dict report_dict(const solver::SolveReport& r) {
  py::dict d;
  d["converged"] = r.converged;
  d["failed"] = r.failed;
  d["iterations"] = r.iterations;
  d["kkt"] = r.kkt;
  d["cost"] = r.cost;
  d["gap_norm"] = r.gap_norm;
  d["qp_iterations"] = r.qp_iterations;
  d["regularisation"] = r.regularisation;
  d["step_lengths"] = r.step_lengths;
  d["time_derivatives"] = r.time_derivatives;
  d["time_backward_pass"] = r.time_backward_pass;
  d["time_line_search"] = r.time_line_search;
  d["time_total"] = r.time_total;
  return d;
}

namespace {

// The session outlives the controller: its registry's plugins made the controller's pieces.
class Controller {
 public:
  Controller(const std::string& config, const std::vector<std::string>& overrides)
      : errors_(&python_model_errors()) {
    *errors_ = PythonErrors{};
    const auto path = value_or_raise(app::resolve_config(config));
    session_ = std::make_unique<app::Session>(value_or_raise(app::open_session(path, overrides)));
    const ConfigView root = session_->config.root();
    robot_ = value_or_raise(multibody::read_robot(value_or_raise(root.table("robot"))));
    controller_ = value_or_raise(mpc::build_controller(root, session_->registry, robot_));
  }

  [[nodiscard]] int nq() const { return robot_.model->nq; }
  [[nodiscard]] int nv() const { return robot_.model->nv; }

  py::dict start(py::handle q, py::handle v, py::handle tau, py::handle force) {
    Keep k;
    const mpc::Measurement m = measurement(q, v, tau, force, k);
    const solver::SolveReport* r = nullptr;
    {
      const py::gil_scoped_release released;
      r = &controller_->start(m);
    }
    errors_->raise_if_any();
    return report_dict(*r);
  }
  void observe(py::handle q, py::handle v, py::handle tau, py::handle force) {
    Keep k;
    controller_->observe(measurement(q, v, tau, force, k));
  }
  py::dict plan(double t) {
    const solver::SolveReport* r = nullptr;
    std::chrono::duration<double> call{};
    {
      const py::gil_scoped_release released;
      const auto start = std::chrono::steady_clock::now();
      r = &controller_->plan(t);
      call = std::chrono::steady_clock::now() - start;
    }
    errors_->raise_if_any();
    py::dict d = report_dict(*r);
    d["time_plan"] = call.count();
    return d;
  }
  py::array_t<double> command(py::handle q, py::handle v, py::handle tau, py::handle force) {
    Keep k;
    Eigen::VectorXd out(nv());
    controller_->command(measurement(q, v, tau, force, k), out);
    return to_array(out);
  }
  [[nodiscard]] const mpc::Controller& controller() const { return *controller_; }

 private:
  struct Keep {
    py::object arrays[4];
  };
  mpc::Measurement measurement(py::handle q, py::handle v, py::handle tau, py::handle force,
                               Keep& k) const {
    mpc::Measurement m{vector_argument(q, "q", nq(), k.arrays[0]),
                       vector_argument(v, "v", nv(), k.arrays[1]),
                       vector_argument(tau, "tau", nv(), k.arrays[2])};
    m.force = vector_argument(force, "force", 3, k.arrays[3]);
    return m;
  }

  PythonErrors* errors_;
  std::unique_ptr<app::Session> session_;
  multibody::RobotSetup robot_;
  std::unique_ptr<mpc::Controller> controller_;
};

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<solver::Plan>(m, "Plan", "A solve's trajectory: xs (N + 1), us (N), gains K (N)")
      .def_readonly("xs", &solver::Plan::xs)
      .def_readonly("us", &solver::Plan::us)
      .def_readonly("K", &solver::Plan::K)
      .def_readonly("start_time", &solver::Plan::start_time)
      .def_readonly("dt", &solver::Plan::dt)
      .def_property_readonly("horizon", &solver::Plan::horizon);

  py::class_<Controller>(m, "Controller",
                         "The MPC controller of a config, driven as the closed loop drives it")
      .def_static(
          "from_config",
          [](const std::string& config, const std::vector<std::string>& overrides) {
            return std::make_unique<Controller>(config, overrides);
          },
          py::arg("config"), py::arg("overrides") = std::vector<std::string>{})
      .def_property_readonly("nq", &Controller::nq)
      .def_property_readonly("nv", &Controller::nv)
      .def("start", &Controller::start, py::arg("q"), py::arg("v"), py::arg("tau"),
           py::arg("force"), "The offline solve at t = 0 from the first measurement")
      .def("observe", &Controller::observe, py::arg("q"), py::arg("v"), py::arg("tau"),
           py::arg("force"), "A plant measurement (q, v, measured tau, contact force, world)")
      .def("plan", &Controller::plan, py::arg("t"),
           "Re-plans at time t: the warm-started solve from the measurements since the last plan")
      .def("command", &Controller::command, py::arg("q"), py::arg("v"), py::arg("tau"),
           py::arg("force"), "The torque command for one plant cycle")
      .def_property_readonly(
          "plan_in_force", [](const Controller& c) { return c.controller().commanded_plan(); },
          "The plan the command follows (the newest good one, or a fallback's)")
      .def_property_readonly(
          "status",
          [](const Controller& c) { return std::string(mpc::to_string(c.controller().status())); })
      .def_property_readonly("plans", [](const Controller& c) { return c.controller().plans(); })
      .def_property_readonly("formulation", [](const Controller& c) {
        return std::string(c.controller().formulation().name());
      });
}

}  // namespace ffmpc::python
