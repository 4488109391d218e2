// bench_formulations: the cost of the three formulations.
// - CalcDiff/<formulation>: one calc + calc_diff of the dynamics of one node (iiwa, 6 DoF, 1D
//   contact active).
// - MpcLoop/<formulation>: the anchor's protocol (anchor_timings.md): solve the contact-phase OCP
//   (hold 50 N, N = 5, Δt = 3 ms) to convergence, then 2000 times set x0 = previous x₁ + Gaussian
//   noise (σ 1e-3 q, 1e-2 v, 0.5 N λ; τ of torque_feedback unperturbed) and re-solve warm-started
//   (shifted), ≤ 8 iterations, KKT tolerance 1e-4. Counters: mean solve time, iterations,
//   derivative passes (calc_diff of the whole problem) per solve, time per pass, and the backward
//   pass (Riccati + rollout + KKT) per iteration and per pass (one per derivative pass).
// - CalcDiff/force_feedback/numerical, MpcLoop/force_feedback/numerical: the same with the linear
//   contact model differentiated numerically (mpc::ContactModelNumDiff, what a contact model
//   that implements only calc gets): the price of not writing its calc_diff.
// - MpcLoopChain/<formulation>/<dof>: the same loop on serial 6- and 12-DoF chains: how the cost
//   grows with the state size (nx = 2n, 3n, 2n + 1).
// - MpcLoopBounds/force_feedback/<bounds>: the MpcLoop of force_feedback solved by CsqpSolver
//   with the URDF's torque limits and lambda_z >= 0 on every node ("limits": inactive in this
//   task, the cost of carrying them), or with lambda_z >= 50 N, the reference, so that the bound
//   is active about half of the time ("active"). Extra counter: qp_iterations, the ADMM inner
//   iterations (Riccati passes) per solve; compare with MpcLoop/force_feedback of the same run.
// - MpcLoop/<formulation>/plans: MpcLoop with each solve's plan written to a plans.bin in the
//   temporary folder, as `[log] plans = true` does (experiment::PlansFile: the prediction at
//   every node and the record streamed): the same solves, so that its solve_cpu_us less
//   MpcLoop's is the logging's cost. Extra counter: plans_bytes_per_solve.
// - Workspace/<formulation>: the heap one node holds (allocation_counter.hpp), from the same
//   contact OCP built with N = 5 and N = 105 nodes: problem_node_bytes (the node's action and its
//   data, with its initial-guess x and u), solver_node_bytes (the SQP solver's, after one solve),
//   node_bytes (both); robot_data_bytes: one multibody::Data of the robot, for scale (each node's
//   dynamics holds at least one).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "ffmpc/core/config.hpp"
#include "ffmpc/experiment/plans_file.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/multibody/multibody.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/allocation_counter.hpp"
#include "ffmpc_test/contact_ocp.hpp"

namespace {

using namespace ffmpc;

// CPU time of this thread (the machine is shared: wall-clock figures include other processes).
double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
using Eigen::VectorXd;

plugin::Registry& registry() {
  static plugin::Registry r = [] {
    plugin::Registry out;
    for (const char* name : {"classical", "torque_feedback", "force_feedback"}) {
      auto loaded =
          plugin::load_plugin(std::string(FFMPC_PLUGIN_DIR) + "/ffmpc_plugin_" + name + ".so", out);
      if (!loaded) throw std::runtime_error(loaded.error().to_string());
    }
    return out;
  }();
  // The linear model differentiated numerically, for the */numerical benchmarks.
  static const bool numerical = [] {
    r.add<mpc::ContactModel>(
        "linear_numerical",
        [](const mpc::ContactModelContext& context,
           const ConfigView& contact) -> Result<std::unique_ptr<mpc::ContactModel>> {
          auto linear = r.create<mpc::ContactModel>("linear", context, contact);
          if (!linear) return std::unexpected(std::move(linear.error()));
          return std::make_unique<mpc::ContactModelNumDiff>(std::move(*linear));
        });
    return true;
  }();
  static_cast<void>(numerical);
  return r;
}

// A serial chain of n revolute joints (axes alternating z, y), 0.2 m links, a `contact` frame at
// the tip.
std::string chain_urdf(int n) {
  std::ostringstream x;
  x << "<robot name=\"chain" << n << "\"><link name=\"base\"/>";
  for (int i = 0; i < n; ++i) {
    x << "<link name=\"l" << i << "\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\""
      << 2.0 - 0.1 * i << "\"/><inertia ixx=\"0.02\" iyy=\"0.02\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" "
      << "iyz=\"0\"/></inertial></link>";
    x << "<joint name=\"j" << i << "\" type=\"revolute\"><parent link=\""
      << (i == 0 ? std::string("base") : "l" + std::to_string(i - 1)) << "\"/><child link=\"l" << i
      << "\"/><origin xyz=\"0 0 " << (i == 0 ? 0.1 : 0.2) << "\"/><axis xyz=\""
      << (i % 2 == 0 ? "0 0 1" : "0 1 0")
      << "\"/><limit effort=\"300\" velocity=\"3\" lower=\"-3\" upper=\"3\"/></joint>";
  }
  x << "<link name=\"contact\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"l" << n - 1
    << "\"/><child link=\"contact\"/><origin xyz=\"0 0 0.2\"/></joint></robot>";
  return x.str();
}

struct Robot {
  std::shared_ptr<const multibody::Model> model;
  multibody::FrameId contact;
  VectorXd q0;
};

Robot iiwa() {
  auto m = multibody::load_urdf(std::string(FFMPC_SOURCE_DIR) + "/robots/iiwa14_ft_shell.urdf",
                                {{"A7", 0.0}});
  if (!m) throw std::runtime_error(m.error().to_string());
  Robot r;
  r.model = std::make_shared<const multibody::Model>(std::move(*m));
  r.contact = *r.model->frame_id("contact");
  r.q0 = VectorXd(6);
  r.q0 << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  return r;
}

Robot chain(int n) {
  auto m = multibody::parse_urdf(chain_urdf(n), "chain.urdf");
  if (!m) throw std::runtime_error(m.error().to_string());
  Robot r;
  r.model = std::make_shared<const multibody::Model>(std::move(*m));
  r.contact = *r.model->frame_id("contact");
  r.q0 = VectorXd::Zero(n);
  for (int i = 1; i < n; i += 2) r.q0[i] = (i == 1 ? 0.6 : 0.25);
  return r;
}

// `contact_model`: force_feedback's.
std::unique_ptr<mpc::Formulation> make(const std::string& name, const Robot& robot,
                                       const std::string& contact_model = "linear") {
  std::string toml = "[controller]\n[controller.contact]\naxes = \"z\"\n";
  if (name == "force_feedback") {
    toml += "model = \"" + contact_model + "\"\nstiffness = [1000.0]\ndamping = [100.0]\n";
  }
  if (name == "torque_feedback") toml += "[controller.actuation]\ncutoff_hz = 50.0\n";
  auto config = Config::parse(toml, "bench.toml");
  auto controller = config->root().table("controller");
  mpc::FormulationContext context{robot.model, robot.contact, 0.003, 500.0, std::cref(registry())};
  auto f = registry().create<mpc::Formulation>(name, context, *controller);
  if (!f) throw std::runtime_error(f.error().to_string());
  return std::move(*f);
}

void calc_diff(benchmark::State& state, const std::string& name,
               const std::string& contact_model = "linear") {
  const Robot robot = iiwa();
  auto f = make(name, robot, contact_model);
  auto ocp = test::make_contact_ocp(*f, robot.model, robot.q0, 5, 50.0);
  const auto& dyn = *f->dynamics();
  auto d = dyn.make_data();
  const ocp::ContactMode mode = ocp.problem->running(0).contact();
  for (auto _ : state) {
    dyn.calc(*d, mode, ocp.xs[0], ocp.us[0]);
    dyn.calc_diff(*d, mode, ocp.xs[0], ocp.us[0]);
    benchmark::DoNotOptimize(d->Fx.data());
  }
}

enum class Bounds { off, limits, active };

// Bounds::limits: |tau| <= the URDF's effort limits, lambda_z >= 0; Bounds::active: the same with
// lambda_z >= 50 N.
void add_bounds(ocp::Problem& problem, const mpc::Formulation& f, Bounds bounds) {
  const auto& layout = f.dynamics()->signal_layout();
  const Eigen::Index nc = layout[ocp::Signal::lambda].dim;
  ocp::NodeConstraints c;
  const VectorXd& effort = f.model().effort_limit;
  c.bounds.push_back({ocp::Signal::tau, -effort, effort});
  VectorXd lower = VectorXd::Constant(nc, -std::numeric_limits<double>::infinity());
  lower[nc - 1] = bounds == Bounds::active ? 50.0 : 0.0;
  c.bounds.push_back({ocp::Signal::lambda, lower,
                      VectorXd::Constant(nc, std::numeric_limits<double>::infinity())});
  for (int k = 0; k <= problem.horizon(); ++k) {
    ocp::Action& a = k < problem.horizon() ? problem.running(k) : problem.terminal();
    if (!a.set_constraints(c)) throw std::runtime_error("bench: bounds refused");
  }
}

std::unique_ptr<solver::Solver> make_solver(ocp::Problem& problem, solver::SqpOptions options,
                                            Bounds bounds) {
  if (bounds == Bounds::off) return std::make_unique<solver::SqpSolver>(problem, options);
  return std::make_unique<solver::CsqpSolver>(problem, options);
}

void mpc_loop(benchmark::State& state, const std::string& name, const Robot& robot,
              Bounds bounds = Bounds::off, const std::string& contact_model = "linear",
              bool log_plans = false) {
  auto f = make(name, robot, contact_model);
  auto ocp = test::make_contact_ocp(*f, robot.model, robot.q0, 5, 50.0);
  if (bounds != Bounds::off) add_bounds(*ocp.problem, *f, bounds);
  solver::SqpOptions offline;
  offline.max_iterations = 100;
  offline.kkt_tolerance = 1e-4;
  solver::SqpOptions online = offline;
  online.max_iterations = 8;
  std::mt19937 rng(19);
  std::normal_distribution<double> noise(0.0, 1.0);
  double solve_time = 0.0, iterations = 0.0, passes = 0.0, derivative_time = 0.0;
  double backward_time = 0.0, converged = 0.0, cpu_time = 0.0, qp_iterations = 0.0;
  int solves = 0;
  const std::filesystem::path plans_path =
      std::filesystem::temp_directory_path() / ("bench_formulations_plans_" + name + ".bin");
  std::optional<experiment::PlansFile> plans;
  if (log_plans) {
    auto file = experiment::PlansFile::create(plans_path, *f, ocp.problem->horizon());
    if (!file) throw std::runtime_error(file.error().to_string());
    plans.emplace(std::move(*file));
  }
  for (auto _ : state) {
    state.PauseTiming();
    ocp.problem->set_x0(ocp.x0);
    auto first = make_solver(*ocp.problem, offline, bounds);
    first->set_initial_guess(ocp.xs, ocp.us);
    first->solve(0.0);
    auto solver = make_solver(*ocp.problem, online, bounds);
    solver::Solver& sqp = *solver;
    sqp.set_initial_guess(first->plan().xs, first->plan().us);
    VectorXd x0(f->nx());
    state.ResumeTiming();
    // The thread's CPU clock is read around the whole loop, not around each solve: a read is a
    // system call in this VM (1.3-1.7 us idle, up to 5 us under load), and per solve about one
    // read's worth fell inside the figure. The loop's other work is inside it now: the
    // warm-start shift (part of every MPC cycle) and the noise and set_x0 (well under 1 us).
    const double t0 = thread_seconds();
    for (int i = 0; i < 2000; ++i) {
      test::noisy_next_state(*f, sqp.plan().xs[1], rng, noise, x0);
      ocp.problem->set_x0(x0);
      sqp.shift();
      const auto& r = sqp.solve(0.0);
      if (plans) plans->write(sqp.plan(), *ocp.problem);
      solve_time += r.time_total;
      iterations += r.iterations;
      // One calc_diff per iteration, plus the one of the final KKT check when it converged.
      const int p = r.iterations + (r.converged ? 1 : 0);
      passes += p;
      derivative_time += r.time_derivatives;
      backward_time += r.time_backward_pass;
      converged += r.converged ? 1.0 : 0.0;
      qp_iterations += r.qp_iterations;
      ++solves;
    }
    cpu_time += thread_seconds() - t0;
  }
  const double n = solves;
  state.counters["solve_us"] = 1e6 * solve_time / n;
  state.counters["solve_cpu_us"] = 1e6 * cpu_time / n;
  // The solver's breakdown is wall-clock; scaled by CPU / wall of the same solves.
  const double cpu_share = cpu_time / solve_time;
  state.counters["cpu_us_per_pass"] = 1e6 * cpu_share * derivative_time / passes;
  state.counters["cpu_backward_us_per_iter"] =
      1e6 * cpu_share * backward_time / std::max(1.0, iterations);
  state.counters["iterations"] = iterations / n;
  state.counters["passes"] = passes / n;
  state.counters["us_per_pass"] = 1e6 * derivative_time / passes;
  state.counters["backward_us_per_iter"] = 1e6 * backward_time / std::max(1.0, iterations);
  // A solve runs one backward pass more than it takes steps (the last one, at the converged
  // iterate, feeds only the KKT test): per pass, the figure to compare with one Riccati step.
  state.counters["cpu_backward_us_per_pass"] = 1e6 * cpu_share * backward_time / passes;
  state.counters["converged"] = converged / n;
  state.counters["nx"] = f->nx();
  if (bounds != Bounds::off) state.counters["qp_iterations"] = qp_iterations / n;
  if (plans) {
    if (!plans->file().sync()) throw std::runtime_error("bench: plans.bin not written");
    const auto header =
        dump_json(experiment::plans_header(*f, ocp.problem->horizon()), -1).size() + 1;
    state.counters["plans_bytes_per_solve"] =
        static_cast<double>(std::filesystem::file_size(plans_path) - header) / n;
    plans.reset();
    std::filesystem::remove(plans_path);
  }
}

struct HeldBytes {
  double problem = 0.0;
  double solver = 0.0;
};

HeldBytes held_bytes(const mpc::Formulation& f, const Robot& robot, int horizon) {
  const std::size_t before = test::live_bytes();
  auto ocp = test::make_contact_ocp(f, robot.model, robot.q0, horizon, 50.0);
  const std::size_t built = test::live_bytes();
  solver::SqpOptions options;
  options.max_iterations = 1;
  solver::SqpSolver sqp(*ocp.problem, options);
  sqp.set_initial_guess(ocp.xs, ocp.us);
  sqp.solve(0.0);
  return {static_cast<double>(built - before), static_cast<double>(test::live_bytes() - built)};
}

void workspace(benchmark::State& state, const std::string& name, const Robot& robot) {
  auto f = make(name, robot);
  for (auto _ : state) {
    const HeldBytes small = held_bytes(*f, robot, 5);
    const HeldBytes large = held_bytes(*f, robot, 105);
    state.counters["problem_node_bytes"] = (large.problem - small.problem) / 100.0;
    state.counters["solver_node_bytes"] = (large.solver - small.solver) / 100.0;
    state.counters["node_bytes"] =
        (large.problem + large.solver - small.problem - small.solver) / 100.0;
  }
  const std::size_t before = test::live_bytes();
  {
    const multibody::Data data(*robot.model);
    state.counters["robot_data_bytes"] = static_cast<double>(test::live_bytes() - before);
  }
  state.counters["nx"] = f->nx();
}

void register_all() {
  static const Robot robot = iiwa();
  static const Robot chain6 = chain(6);
  static const Robot chain12 = chain(12);
  for (const std::string name : {"classical", "torque_feedback", "force_feedback"}) {
    benchmark::RegisterBenchmark(("CalcDiff/" + name).c_str(), [name](benchmark::State& s) {
      calc_diff(s, name);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("MpcLoop/" + name).c_str(),
                                 [name](benchmark::State& s) { mpc_loop(s, name, robot); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark(
        ("MpcLoop/" + name + "/plans").c_str(),
        [name](benchmark::State& s) { mpc_loop(s, name, robot, Bounds::off, "linear", true); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark(("Workspace/" + name).c_str(),
                                 [name](benchmark::State& s) { workspace(s, name, robot); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    if (name == "force_feedback") {
      benchmark::RegisterBenchmark(
          ("CalcDiff/" + name + "/numerical").c_str(),
          [name](benchmark::State& s) { calc_diff(s, name, "linear_numerical"); })
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("MpcLoop/" + name + "/numerical").c_str(),
                                   [name](benchmark::State& s) {
                                     mpc_loop(s, name, robot, Bounds::off, "linear_numerical");
                                   })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
      for (const auto& [label, bounds] :
           {std::pair{"limits", Bounds::limits}, std::pair{"active", Bounds::active}}) {
        benchmark::RegisterBenchmark(
            ("MpcLoopBounds/" + name + "/" + label).c_str(),
            [name, bounds](benchmark::State& s) { mpc_loop(s, name, robot, bounds); })
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
      }
    }
    for (const Robot* r : {&chain6, &chain12}) {
      benchmark::RegisterBenchmark(
          ("MpcLoopChain/" + name + "/" + std::to_string(r->model->nv)).c_str(),
          [name, r](benchmark::State& s) { mpc_loop(s, name, *r); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
