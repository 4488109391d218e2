// Time per SQP iteration, and per node per iteration, on the 7-DoF iiwa end-effector reach
// (free space, dt = 10 ms) for several horizons, split into derivatives / backward pass / line
// search from the solver's own report; with ABA derivatives and one node's calc + calc_diff
// measured in the same run for scale. Each timed solve starts from the same iterate (two SQP
// iterations into the cold solve) and takes exactly one iteration. Counter node_bytes: the heap
// the problem and the solver hold per node (allocation_counter.hpp), from the same build at N and
// at N + 100 nodes.
#include <benchmark/benchmark.h>

#include <vector>

#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/static_torque.hpp"
#include "ffmpc/solver/riccati.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/allocation_counter.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace {

using namespace ffmpc;

const std::shared_ptr<const multibody::Model>& iiwa() {
  static const std::shared_ptr<const multibody::Model> model = test::load_iiwa();
  return model;
}

// The bytes a reach problem of `horizon` nodes and its solver hold after one solve.
double held_bytes(int horizon) {
  const std::size_t before = test::live_bytes();
  ocp::Problem problem = test::make_iiwa_reach(iiwa(), horizon, 0.01);
  solver::SqpOptions options;
  options.max_iterations = 1;
  solver::SqpSolver sqp(problem, options);
  sqp.solve();
  return static_cast<double>(test::live_bytes() - before);
}

void BM_SqpIteration(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  ocp::Problem problem = test::make_iiwa_reach(iiwa(), N, 0.01);
  solver::SqpOptions options;
  options.max_iterations = 2;
  options.kkt_tolerance = 0.0;
  solver::SqpSolver sqp(problem, options);
  sqp.solve();
  const std::vector<Eigen::VectorXd> xs = sqp.xs();
  const std::vector<Eigen::VectorXd> us = sqp.us();
  options.max_iterations = 1;
  sqp.set_options(options);

  double derivatives = 0.0, backward = 0.0, line_search = 0.0, total = 0.0, steps = 0.0;
  for (auto _ : state) {
    sqp.set_initial_guess(xs, us);
    const solver::SolveReport& r = sqp.solve();
    derivatives += r.time_derivatives;
    backward += r.time_backward_pass;
    line_search += r.time_line_search;
    total += r.time_total;
    steps += static_cast<double>(r.step_lengths.empty() ? 0.0 : r.step_lengths[0]);
  }
  const double n = static_cast<double>(state.iterations());
  const double us_per = 1e6 / n;
  state.counters["iter_us"] = total * us_per;
  state.counters["node_iter_us"] = total * us_per / N;
  state.counters["deriv_us"] = derivatives * us_per;
  state.counters["backward_us"] = backward * us_per;
  state.counters["linesearch_us"] = line_search * us_per;
  state.counters["alpha"] = steps / n;
  state.counters["node_bytes"] = (held_bytes(N + 100) - held_bytes(N)) / 100.0;
}
BENCHMARK(BM_SqpIteration)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);

// A warm-started MPC loop as in the study's controller (N = 5, dt = 3 ms, at most 8 iterations,
// KKT tolerance 1e-4): each cycle the measured state is the previous plan's x_1 plus a small
// deterministic disturbance, the solution is shifted and re-solved.
void BM_MpcLoop(benchmark::State& state) {
  ocp::Problem problem = test::make_iiwa_reach(iiwa(), 5, 0.003);
  solver::SqpOptions options;
  options.max_iterations = 100;
  options.kkt_tolerance = 1e-4;
  solver::SqpSolver sqp(problem, options);
  sqp.solve();
  options.max_iterations = 8;
  options.filter_size = 8;
  sqp.set_options(options);
  Eigen::VectorXd x0 = problem.x0();
  double iterations = 0.0;
  int cycle = 0;
  for (auto _ : state) {
    x0 = sqp.xs()[1];
    x0[7 + cycle % 7] += 1e-3;  // a velocity disturbance, one joint per cycle
    problem.set_x0(x0);
    sqp.shift();
    iterations += sqp.solve().iterations;
    ++cycle;
  }
  state.counters["iterations"] = iterations / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MpcLoop)->Unit(benchmark::kMicrosecond);

// One running node's Action calc + calc_diff (free dynamics, Euler, the reach's five costs).
void BM_NodeCalcAndCalcDiff(benchmark::State& state) {
  ocp::Problem problem = test::make_iiwa_reach(iiwa(), 1, 0.01);
  const ocp::Action& action = problem.running(0);
  auto data = action.make_data();
  std::vector<Eigen::VectorXd> xs, us;
  for (int i = 0; i < 64; ++i) {
    xs.push_back(Eigen::VectorXd::Random(14));
    us.push_back(20.0 * Eigen::VectorXd::Random(7));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    action.calc(*data, xs[i], us[i]);
    action.calc_diff(*data, xs[i], us[i]);
    benchmark::DoNotOptimize(data->Lzz.data());
    i = (i + 1) % xs.size();
  }
}
BENCHMARK(BM_NodeCalcAndCalcDiff)->Unit(benchmark::kMicrosecond);

void BM_AbaDerivatives(benchmark::State& state) {
  const multibody::Model& model = *iiwa();
  multibody::Data data(model);
  std::vector<Eigen::VectorXd> qs, vs, taus;
  for (int i = 0; i < 64; ++i) {
    qs.push_back(Eigen::VectorXd::Random(7));
    vs.push_back(Eigen::VectorXd::Random(7));
    taus.push_back(20.0 * Eigen::VectorXd::Random(7));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    multibody::compute_aba_derivatives(model, data, qs[i], vs[i], taus[i]);
    benchmark::DoNotOptimize(data.ddq_dq.data());
    i = (i + 1) % qs.size();
  }
}
BENCHMARK(BM_AbaDerivatives)->Unit(benchmark::kMicrosecond);

// One backward Riccati step on random data at (ndx, nu) = (args 1, 2): the reach's (14, 7), the
// 6-DoF formulations' (12, 6), (13, 6), (15, 6), (18, 6) and the 7-DoF (q, v, λ) and (q, v, τ)
// ones: the fixed-size kernel (arg 0 = 1) against the dynamic-size one (arg 0 = 0), in the same
// process; sizes without a fixed kernel run the dynamic one in both (riccati.hpp).
void BM_RiccatiStep(benchmark::State& state) {
  const bool fixed = state.range(0) == 1 &&
                     solver::riccati_step_fixed(static_cast<int>(state.range(1)),
                                                static_cast<int>(state.range(2))) != nullptr;
  const int ndx = static_cast<int>(state.range(1)), nu = static_cast<int>(state.range(2));
  std::srand(1);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(ndx + nu, ndx + nu);
  const Eigen::MatrixXd Lzz = A * A.transpose() + Eigen::MatrixXd::Identity(ndx + nu, ndx + nu);
  const Eigen::VectorXd Lz = Eigen::VectorXd::Random(ndx + nu);
  const Eigen::MatrixXd Fx =
      Eigen::MatrixXd::Identity(ndx, ndx) + 0.1 * Eigen::MatrixXd::Random(ndx, ndx);
  const Eigen::MatrixXd Fu = 0.1 * Eigen::MatrixXd::Random(ndx, nu);
  const Eigen::VectorXd f = 1e-3 * Eigen::VectorXd::Random(ndx);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(ndx, ndx);
  const Eigen::MatrixXd V_next = B * B.transpose();
  const Eigen::VectorXd v_next = Eigen::VectorXd::Random(ndx);
  Eigen::MatrixXd V(ndx, ndx), K(nu, ndx);
  Eigen::VectorXd v(ndx), k(nu);
  solver::RiccatiWorkspace ws(ndx, nu);
  const solver::RiccatiStep step =
      fixed ? solver::riccati_step_fixed(ndx, nu) : &solver::riccati_step_dynamic;
  const solver::RiccatiInput in{Lzz, Lz, Fx, Fu, f, V_next, v_next, 1e-9};
  solver::RiccatiOutput out{V, v, K, k};
  for (auto _ : state) {
    benchmark::DoNotOptimize(step(in, out, ws));
    benchmark::DoNotOptimize(V.data());
  }
  state.SetLabel(fixed ? "fixed-size" : "dynamic-size");
}
BENCHMARK(BM_RiccatiStep)
    ->ArgsProduct({{0, 1}, {12, 13, 15, 18}, {6}})
    ->ArgsProduct({{0, 1}, {14, 15, 17, 21}, {7}})
    ->Unit(benchmark::kMicrosecond);

// The torque term's tau_g(q) and d tau_g / dq for one node: the cost's own calc + calc_diff on the
// dynamics' kinematics (arg 1) against the multibody RNEA route it replaced, static_torque +
// compute_static_torque_derivatives in a Data of its own (arg 0), on the same 64 random states.
void BM_StaticTorque(benchmark::State& state) {
  const bool cost_kernel = state.range(0) == 1;
  ocp::Problem problem = test::make_iiwa_reach(iiwa(), 1, 0.01);
  const ocp::Action& action = problem.running(0);
  std::size_t index = 0;
  for (std::size_t i = 0; i < action.cost_count(); ++i) {
    if (action.cost_name(i) == "torque") index = i;
  }
  const ocp::Cost& cost = action.cost(index);
  multibody::Data own(*iiwa());
  multibody::ExternalForce zero_force;  // the replaced route's: zero wrench at the contact frame
  zero_force.frame = *iiwa()->frame_id("contact");
  std::vector<Eigen::VectorXd> xs;
  std::vector<std::unique_ptr<ocp::ActionData>> data;
  for (int i = 0; i < 64; ++i) {
    xs.push_back(Eigen::VectorXd::Random(14));
    data.push_back(action.make_data());
    action.calc(*data.back(), xs.back(), 20.0 * Eigen::VectorXd::Random(7));  // the kinematics
  }
  std::size_t i = 0;
  for (auto _ : state) {
    if (cost_kernel) {
      ocp::CostData& d = *data[i]->costs[index];
      cost.calc(d, data[i]->signals());
      cost.calc_diff(d, data[i]->signals());
      benchmark::DoNotOptimize(d.R.data());
    } else {
      multibody::static_torque(*iiwa(), own, xs[i].head(7), zero_force);
      multibody::compute_static_torque_derivatives(*iiwa(), own, xs[i].head(7), zero_force);
      benchmark::DoNotOptimize(own.dtau_dq.data());
    }
    i = (i + 1) % xs.size();
  }
  state.SetLabel(cost_kernel ? "cost kernel" : "multibody RNEA route");
}
BENCHMARK(BM_StaticTorque)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
