// ffmpc.Problem and ffmpc.Solver: the OCP of a config, or of its pieces given as dicts, built by
// the controller's own steps (mpc::build_problem, build_task, build_solver; the same registry and
// plugins), and a solver of the registry bound on its own: solve (GIL released), the plan and the
// report, warm start and shift. A dict goes through the same TOML reader as a file
// (ffmpc.experiment.toml_document), so an error names the key as it does for a file.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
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
namespace {

// Config tables given as dicts, parsed as a document called `what` (toml_document).
Config parse_tables(const py::dict& tables, const std::string& what) {
  const auto text = py::module_::import("ffmpc.experiment")
                        .attr("toml_document")(tables, what)
                        .cast<std::string>();
  return value_or_raise(Config::parse(text, what));
}

class Problem {
 public:
  // The OCP of a config as ffmpc.Controller builds it (the whole config checked first, as
  // `ffmpc run` checks it), its task's settings applied at t = 0 from the robot at rest.
  static std::unique_ptr<Problem> from_config(const std::string& config,
                                              const std::vector<std::string>& overrides) {
    const auto path = value_or_raise(app::resolve_config(config));
    app::Session session = value_or_raise(app::open_session(path, overrides));
    if (auto errors = app::validate(session); !errors.empty()) raise_all(errors);
    auto p = std::unique_ptr<Problem>(new Problem(std::move(session)));
    const ConfigView root = p->session_.config.root();
    p->build(value_or_raise(root.tables("cost")));
    p->task_ = value_or_raise(mpc::build_task(value_or_raise(root.table("task")), *p->parts_,
                                              p->robot_, p->session_.registry));
    p->nodes_.emplace(
        value_or_raise(mpc::TaskNodes::make(*p->parts_->formulation, p->parts_->problem, *p->task_,
                                            p->parts_->settings.offline_disable)));
    Keep k;
    p->nodes_->prepare(0.0, p->measurement(py::none(), py::none(), py::none(), py::none(), k));
    return p;
  }

  // The OCP of [robot], [controller] and [[cost]] tables given as dicts, without a task.
  static std::unique_ptr<Problem> from_parts(const py::dict& tables) {
    Config config = parse_tables(tables, "ffmpc.Problem.from_parts");
    auto p =
        std::unique_ptr<Problem>(new Problem(value_or_raise(app::open_session(std::move(config)))));
    p->build(value_or_raise(p->session_.config.root().tables("cost")));
    if (auto errors = p->session_.config.unknown_keys(); !errors.empty()) raise_all(errors);
    return p;
  }

  [[nodiscard]] ocp::Problem& ocp() { return parts_->problem; }
  [[nodiscard]] const ocp::Problem& ocp() const { return parts_->problem; }
  [[nodiscard]] const mpc::ProblemParts& parts() const { return *parts_; }
  [[nodiscard]] const ConfigView& controller() const { return *controller_; }
  [[nodiscard]] const plugin::Registry& registry() const { return session_.registry; }
  [[nodiscard]] int nq() const { return robot_.model->nq; }
  [[nodiscard]] int nv() const { return robot_.model->nv; }

  py::array_t<double> x0() const { return to_array(ocp().x0()); }
  void set_x0(const py::handle& x0) {
    py::object keep;
    ocp().set_x0(vector_argument(x0, "x0", ocp().nx(), keep));
  }

  // The task's settings at time t from a measurement (the robot at rest where not given).
  void update(double t, const py::object& q, const py::object& v, const py::object& tau,
              const py::object& force) {
    Keep k;
    tasked().prepare(t, measurement(q, v, tau, force, k));
  }
  void prepare_offline(const py::object& q, const py::object& v, const py::object& tau,
                       const py::object& force) {
    Keep k;
    tasked().prepare_offline(measurement(q, v, tau, force, k));
  }

  // The guess at rest at x0, u = τ_g(q0) on every node (the offline solve's).
  [[nodiscard]] py::tuple rest_guess() const {
    const ocp::Problem& p = ocp();
    std::vector<Eigen::VectorXd> xs(static_cast<std::size_t>(p.horizon()) + 1);
    std::vector<Eigen::VectorXd> us(static_cast<std::size_t>(p.horizon()), Eigen::VectorXd(p.nu()));
    const auto data = parts_->formulation->make_data();
    parts_->formulation->rest_guess(*data, p.x0(), p.running(0).contact(), xs, us);
    return py::make_tuple(xs, us);
  }

  [[nodiscard]] py::dict settings() const {
    const mpc::ControllerSettings& s = parts_->settings;
    py::dict d;
    d["solver"] = s.solver;
    d["rate_hz"] = s.rate_hz;
    d["offline_iterations"] = s.offline_iterations;
    d["max_bad_plans"] = s.max_bad_plans;
    d["command"] = s.command == mpc::CommandMode::riccati ? "riccati" : "hold";
    d["x0"] = s.x0 == mpc::InitialStateFilter::newest ? "newest" : "average";
    return d;
  }

  [[nodiscard]] bool has_task() const { return nodes_.has_value(); }

  // ffmpc.check_derivatives on a Python cost term: dr/dz on this problem's signals at `points`
  // points about (x0, the rest control), out of contact and in contact at x0's contact position.
  [[nodiscard]] py::tuple check_cost(const py::object& cls, const py::dict& parameters, int points,
                                     std::uint64_t seed, double tolerance) const {
    const mpc::Formulation& f = *parts_->formulation;
    const ocp::CostContext context{robot_.model, f.dynamics()->signal_layout(),
                                   robot_.contact_frame, robot_.q0};
    PythonErrors& errors = python_model_errors();
    errors = PythonErrors{};
    const std::unique_ptr<ocp::Cost> cost = make_python_cost(cls, cls(**parameters), context);
    if (auto s = cost->check(context.layout); !s) raise(s.error());
    const ocp::Problem& p = ocp();
    const auto data = f.make_data();
    std::array<ocp::ContactMode, 2> modes{};
    modes[1].active = true;
    modes[1].anchor = f.contact_position(*data, p.x0());
    Eigen::VectorXd u0(p.nu());
    f.initial_control(*data, p.x0(), modes[0], Eigen::Vector3d::Zero(), u0);
    testing::PointOptions options;
    options.count = points;
    options.seed = seed;
    const auto sample = testing::random_points(p.x0(), u0, modes, options);
    const testing::DerivativeReport report = testing::check_cost(*cost, *f.dynamics(), sample);
    errors.raise_if_any();
    return checker_result(report, tolerance);
  }

 private:
  struct Keep {
    py::object arrays[4];
  };

  explicit Problem(app::Session session) : session_(std::move(session)) {
    const ConfigView root = session_.config.root();
    robot_ = value_or_raise(multibody::read_robot(value_or_raise(root.table("robot"))));
    controller_ = value_or_raise(root.table("controller"));
    rest_tau_ = Eigen::VectorXd::Zero(nv());
  }
  void build(const std::vector<ConfigView>& costs) {
    parts_.emplace(
        value_or_raise(mpc::build_problem(*controller_, costs, session_.registry, robot_)));
  }
  mpc::TaskNodes& tasked() {
    if (!nodes_) {
      throw FrameworkError(
          "this problem has no task (Problem.from_parts): set its x0 and its nodes directly");
    }
    return *nodes_;
  }
  // A measurement of the arguments given, the robot at rest (q0, v0, no torque, no force) in
  // the others.
  mpc::Measurement measurement(const py::object& q, const py::object& v, const py::object& tau,
                               const py::object& force, Keep& k) const {
    const auto arg = [](const py::object& value, const char* name, const Eigen::VectorXd& rest,
                        py::object& keep) -> Eigen::Map<const Eigen::VectorXd> {
      if (value.is_none()) return {rest.data(), rest.size()};
      return vector_argument(value, name, rest.size(), keep);
    };
    mpc::Measurement m{arg(q, "q", robot_.q0, k.arrays[0]), arg(v, "v", robot_.v0, k.arrays[1]),
                       arg(tau, "tau", rest_tau_, k.arrays[2])};
    m.force = arg(force, "force", rest_force_, k.arrays[3]);
    return m;
  }

  app::Session session_;
  multibody::RobotSetup robot_;
  std::optional<ConfigView> controller_;
  std::optional<mpc::ProblemParts> parts_;
  std::unique_ptr<mpc::Task> task_;
  std::optional<mpc::TaskNodes> nodes_;
  Eigen::VectorXd rest_tau_;
  Eigen::VectorXd rest_force_ = Eigen::VectorXd::Zero(3);
};

// A solver of the registry on a Problem (which it keeps alive).
class Solver {
 public:
  // `name`: none, the problem's [controller] solver. `config`: its keys as a dict ([controller]'s
  // solver keys); none, those of the problem's config.
  Solver(py::object problem, const std::optional<std::string>& name, const py::object& config)
      : owner_(std::move(problem)), problem_(&owner_.cast<Problem&>()) {
    const std::string solver = name.value_or(problem_->parts().settings.solver);
    if (config.is_none()) {
      solver_ = value_or_raise(
          mpc::build_solver(solver, problem_->ocp(), problem_->controller(), problem_->registry()));
    } else {
      py::dict tables;
      tables["controller"] = config;
      const Config parsed = parse_tables(tables, fmt::format("ffmpc.Solver('{}')", solver));
      solver_ = value_or_raise(mpc::build_solver(solver, problem_->ocp(),
                                                 value_or_raise(parsed.root().table("controller")),
                                                 problem_->registry()));
      if (auto errors = parsed.unknown_keys(); !errors.empty()) raise_all(errors);
    }
    const ocp::Problem& p = problem_->ocp();
    xs_.assign(static_cast<std::size_t>(p.horizon()) + 1, Eigen::VectorXd(p.nx()));
    us_.assign(static_cast<std::size_t>(p.horizon()), Eigen::VectorXd(p.nu()));
  }

  // Solves from the current iterate; x0 (none: the problem's) becomes the problem's x0, and
  // max_iterations (none: the solver's) holds for this solve only.
  py::dict solve(const py::object& x0, const std::optional<int>& max_iterations,
                 double start_time) {
    if (!x0.is_none()) problem_->set_x0(x0);
    const int limit = solver_->max_iterations();
    if (max_iterations) {
      if (*max_iterations < 1) throw py::value_error("max_iterations: must be >= 1");
      solver_->set_max_iterations(*max_iterations);
    }
    PythonErrors& errors = python_model_errors();
    errors = PythonErrors{};
    const solver::SolveReport* report = nullptr;
    {
      const py::gil_scoped_release released;
      report = &solver_->solve(start_time);
    }
    solver_->set_max_iterations(limit);
    errors.raise_if_any();
    return report_dict(*report);
  }

  void set_initial_guess(const py::object& xs, const py::object& us) {
    read_trajectory(xs, "xs", xs_);
    read_trajectory(us, "us", us_);
    solver_->set_initial_guess(xs_, us_);
  }
  void shift() { solver_->shift(); }
  [[nodiscard]] const solver::Plan& plan() const { return solver_->plan(); }
  [[nodiscard]] py::dict report() const { return report_dict(solver_->report()); }
  [[nodiscard]] int max_iterations() const { return solver_->max_iterations(); }
  void set_max_iterations(int n) {
    if (n < 1) throw py::value_error("max_iterations: must be >= 1");
    solver_->set_max_iterations(n);
  }

 private:
  // A sequence of len(out) vectors of out[0]'s size (a list of arrays, or a 2-D array's rows).
  static void read_trajectory(const py::object& value, const char* name,
                              std::vector<Eigen::VectorXd>& out) {
    const auto n = static_cast<py::ssize_t>(out.size());
    const Eigen::Index size = out.front().size();
    if (!py::isinstance<py::sequence>(value) && !py::isinstance<py::array>(value)) {
      throw py::value_error(fmt::format("{}: expected {} vectors of {} floats, got {}", name, n,
                                        size, py::str(value.get_type()).cast<std::string>()));
    }
    if (py::len(value) != static_cast<std::size_t>(n)) {
      throw py::value_error(fmt::format("{}: expected {} vectors of {} floats, got {}", name, n,
                                        size, py::len(value)));
    }
    py::ssize_t k = 0;
    for (const py::handle row : value) {
      py::object keep;
      out[static_cast<std::size_t>(k)] =
          vector_argument(row, fmt::format("{}[{}]", name, k).c_str(), size, keep);
      ++k;
    }
  }

  py::object owner_;  // the Problem, alive as long as the solver
  Problem* problem_;
  std::unique_ptr<solver::Solver> solver_;
  std::vector<Eigen::VectorXd> xs_, us_;
};

}  // namespace

void bind_ocp(py::module_& m) {
  py::class_<Problem>(m, "Problem",
                      "The OCP of a config, or of its tables given as dicts (docs/python.md)")
      .def_static("_from_config", &Problem::from_config, py::arg("config"),
                  py::arg("overrides") = std::vector<std::string>{})
      .def_static("_from_parts", &Problem::from_parts, py::arg("tables"))
      .def_property_readonly("horizon", [](const Problem& p) { return p.ocp().horizon(); })
      .def_property_readonly("nx", [](const Problem& p) { return p.ocp().nx(); })
      .def_property_readonly("ndx", [](const Problem& p) { return p.ocp().ndx(); })
      .def_property_readonly("nu", [](const Problem& p) { return p.ocp().nu(); })
      .def_property_readonly("nq", &Problem::nq)
      .def_property_readonly("nv", &Problem::nv)
      .def_property_readonly("dt", [](const Problem& p) { return p.parts().formulation->dt(); })
      .def_property_readonly(
          "formulation",
          [](const Problem& p) { return std::string(p.parts().formulation->name()); })
      .def_property_readonly("costs",
                             [](const Problem& p) { return mpc::cost_term_names(p.ocp()); })
      .def_property_readonly("settings", &Problem::settings)
      .def_property_readonly("has_task", &Problem::has_task)
      .def_property("x0", &Problem::x0, &Problem::set_x0)
      .def("update", &Problem::update, py::arg("t"), py::arg("q") = py::none(),
           py::arg("v") = py::none(), py::arg("tau") = py::none(), py::arg("force") = py::none(),
           "The task's settings at time t from a measurement (the robot at rest where not given)")
      .def("prepare_offline", &Problem::prepare_offline, py::arg("q") = py::none(),
           py::arg("v") = py::none(), py::arg("tau") = py::none(), py::arg("force") = py::none(),
           "The controller's offline solve's nodes: contact off, the offline terms off")
      .def("rest_guess", &Problem::rest_guess,
           "(xs, us) at rest at x0 with u = tau_g(q0): the offline solve's initial guess")
      .def("_check_cost", &Problem::check_cost, py::arg("cls"), py::arg("parameters"),
           py::arg("points"), py::arg("seed"), py::arg("tolerance"));

  py::class_<Solver>(m, "Solver", "A solver of the registry on a Problem")
      .def(py::init<py::object, const std::optional<std::string>&, const py::object&>(),
           py::arg("problem"), py::arg("name") = py::none(), py::arg("config") = py::none())
      .def("solve", &Solver::solve, py::arg("x0") = py::none(),
           py::arg("max_iterations") = py::none(), py::arg("start_time") = 0.0)
      .def("set_initial_guess", &Solver::set_initial_guess, py::arg("xs"), py::arg("us"))
      .def("shift", &Solver::shift)
      .def_property_readonly("plan", &Solver::plan, py::return_value_policy::copy)
      .def_property_readonly("report", &Solver::report)
      .def_property("max_iterations", &Solver::max_iterations, &Solver::set_max_iterations);
}

}  // namespace ffmpc::python
