// The three formulations: derivatives against central finite differences (F_x, F_u, the dense
// signal Jacobians) over formulation × contact dimension × contact on/off, and consistency checks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "ffmpc/ocp/dynamics.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc/testing/derivatives.hpp"
#include "ffmpc_test/contact_ocp.hpp"
#include "fixture.hpp"

namespace ffmpc::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

std::string controller_toml(const std::string& formulation, const std::string& axes,
                            const std::string& extra_contact = "",
                            const std::string& cutoff = "50.0") {
  std::string t = "[controller]\n[controller.contact]\naxes = \"" + axes + "\"\n";
  if (formulation == "force_feedback") {
    t += extra_contact.empty() ? "model = \"linear\"\nstiffness = [1000.0]\ndamping = [100.0]\n"
                               : extra_contact;
  } else {
    t += extra_contact.empty() ? "baumgarte = [5.0, 10.0]\n" : extra_contact;
  }
  if (formulation == "torque_feedback") t += "[controller.actuation]\ncutoff_hz = " + cutoff + "\n";
  return t;
}

// A state near the study's posture, a control near gravity compensation, an anchor below the
// contact point (so Δp and the Baumgarte term are not zero).
struct Point {
  VectorXd x, u;
  ocp::ContactMode mode;
};

Point random_point(const mpc::Formulation& f, bool active, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto& s = *f.state();
  const int nq = s.nq(), nv = s.nv();
  Point p;
  p.x = VectorXd::Zero(s.nx());
  p.u = VectorXd::Zero(f.nu());
  for (int i = 0; i < nq; ++i) p.x[i] = study_q0()[i] + 0.1 * n(rng);
  for (int i = 0; i < nv; ++i) p.x[nq + i] = 0.5 * n(rng);
  auto data = f.make_data();
  f.initial_control(*data, p.x, ocp::ContactMode{true, {}}, Eigen::Vector3d(3.0, -2.0, 50.0), p.u);
  for (int i = 0; i < f.nu(); ++i) p.u[i] += 2.0 * n(rng);
  if (s.layout().ntau > 0) {
    for (int i = 0; i < nv; ++i) p.x[s.tau_offset() + i] = p.u[i] + 3.0 * n(rng);
  }
  if (s.layout().nlambda > 0) {
    for (int i = 0; i < s.layout().nlambda; ++i) p.x[s.lambda_offset() + i] = 20.0 + 10.0 * n(rng);
  }
  p.mode.active = active;
  p.mode.anchor = f.contact_position(*data, p.x) + Eigen::Vector3d(0.002, -0.001, -0.003);
  return p;
}

using Case = std::tuple<std::string, std::string, bool>;  // formulation, axes, contact active

class FormulationDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(FormulationDerivatives, MatchCentralFiniteDifferences) {
  const auto& [name, axes, active] = GetParam();
  auto f = make_formulation(name, controller_toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  const ocp::Dynamics& dyn = *(*f)->dynamics();
  EXPECT_EQ(dyn.signal_layout().contact.naxes, axes == "z" ? 1 : 3);
  const Point p = random_point(**f, active, 7);
  const std::vector<testing::NodePoint> points{{p.x, p.u, p.mode}};
  const testing::DerivativeReport report = testing::check_dynamics(dyn, points);
  EXPECT_TRUE(report.passes(1e-6)) << report.to_string(1e-6);
  // Dense signals: λʳ (classical, torque_feedback), λ̇ (force_feedback).
  const Signal dense = name == "force_feedback" ? Signal::lambda_rate : Signal::lambda;
  ASSERT_EQ(dyn.signal_layout()[dense].structure, ocp::SignalStructure::dense);
  ASSERT_EQ(report.blocks().size(), 3u);
  EXPECT_EQ(report.blocks()[2].block, "d(" + std::string(to_string(dense)) + ")/dz");
  auto d = dyn.make_data();
  dyn.calc(*d, p.mode, p.x, p.u);
  dyn.calc_diff(*d, p.mode, p.x, p.u);
  const MatrixXd& Ds = d->signals.jacobian(dense);
  const int nu = dyn.nu();
  if (active) {
    EXPECT_GT(Ds.cwiseAbs().maxCoeff(), 1e-3);  // the signal does depend on (x, u)
  } else {
    EXPECT_EQ(d->signals.value(dense).cwiseAbs().maxCoeff(), 0.0);
  }
  // The torque_feedback force depends on x only (eq. 10b).
  if (name == "torque_feedback") {
    EXPECT_EQ(Ds.rightCols(nu).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The calc / calc_diff contract (ocp/dynamics.hpp): calc_diff reuses what calc computed at its
// point. On a data that last held another point (and the other contact mode's derivatives),
// calc then calc_diff, twice, equals calc then calc_diff on a fresh data: nothing stale is used.
TEST_P(FormulationDerivatives, CalcDiffReusesOnlyTheLastCalc) {
  const auto& [name, axes, active] = GetParam();
  auto f = make_formulation(name, controller_toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  const ocp::Dynamics& dyn = *(*f)->dynamics();
  const Point p = random_point(**f, active, 7);
  const Point other = random_point(**f, !active, 11);
  auto fresh = dyn.make_data();
  dyn.calc(*fresh, p.mode, p.x, p.u);
  dyn.calc_diff(*fresh, p.mode, p.x, p.u);
  auto used = dyn.make_data();
  dyn.calc(*used, other.mode, other.x, other.u);
  dyn.calc_diff(*used, other.mode, other.x, other.u);
  dyn.calc(*used, p.mode, p.x, p.u);
  const Signal dense = name == "force_feedback" ? Signal::lambda_rate : Signal::lambda;
  for (int call = 0; call < 2; ++call) {
    dyn.calc_diff(*used, p.mode, p.x, p.u);
    EXPECT_LT(rel_error(used->Fx, fresh->Fx), 1e-12);
    EXPECT_LT(rel_error(used->Fu, fresh->Fu), 1e-12);
    EXPECT_LT(rel_error(used->signals.jacobian(dense), fresh->signals.jacobian(dense)), 1e-12);
    EXPECT_LT(rel_error(used->xnext, fresh->xnext), 1e-12);
  }
}

// The Action's Gauss-Newton accumulation (its identity blocks, dense spans and unrolled kernels,
// cost.hpp) equals the dense sums c Rᵀ W² r and c Rᵀ W² R over the study's contact-phase terms,
// from each term's own R, on running and terminal nodes.
TEST_P(FormulationDerivatives, GaussNewtonModelEqualsTheDenseSumOverTheTerms) {
  const auto& [name, axes, active] = GetParam();
  auto f = make_formulation(name, controller_toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  auto ocp = make_contact_ocp(**f, robot().model, study_q0(), 2, 50.0);
  const Point p = random_point(**f, active, 13);
  for (ocp::Action* action : {&ocp.problem->running(0), &ocp.problem->terminal()}) {
    action->contact() = p.mode;
    auto data = action->make_data();
    const VectorXd u = action->terminal() ? VectorXd() : p.u;
    action->calc(*data, p.x, u);
    action->calc_diff(*data, p.x, u);
    const int nz = action->ndx() + action->nu();
    VectorXd Lz = VectorXd::Zero(nz);
    MatrixXd Lzz = MatrixXd::Zero(nz, nz);
    for (std::size_t i = 0; i < action->cost_count(); ++i) {
      const ocp::Cost& cost = action->cost(i);
      const ocp::CostData& d = *data->costs[i];
      const VectorXd w2 =
          action->cost_scale() * cost.weight() * cost.axes_weights().array().square();
      Lz += d.R.transpose() * w2.cwiseProduct(d.r);
      Lzz += d.R.transpose() * w2.asDiagonal() * d.R;
    }
    EXPECT_LT((data->Lz - Lz).lpNorm<Eigen::Infinity>(),
              1e-12 * std::max(1.0, Lz.lpNorm<Eigen::Infinity>()));
    EXPECT_LT((data->Lzz - Lzz).lpNorm<Eigen::Infinity>(),
              1e-12 * std::max(1.0, Lzz.lpNorm<Eigen::Infinity>()));
    EXPECT_GT(Lzz.lpNorm<Eigen::Infinity>(), 0.0);
  }
}

// The terminal node asks its Dynamics only for what its terms read (Action::calc_diff,
// Dynamics::calc_diff_terminal, Cost::derivative_needs). Its terms' residuals, R and the
// Gauss-Newton model equal those on the full calc_diff, and each R matches central finite
// differences of its residual over x: first with the study's terminal terms and a frame
// rotation (no dense signal: F_x is not computed and keeps make_data's zeros), then with a term
// on the dense signal too (λʳ in classical and torque_feedback, λ̇ in force_feedback), which
// needs the full derivatives.
TEST_P(FormulationDerivatives, TerminalNodeCostModelEqualsTheFullDerivativesPath) {
  const auto& [name, axes, active] = GetParam();
  auto f = make_formulation(name, controller_toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  auto ocp = make_contact_ocp(**f, robot().model, study_q0(), 2, 50.0);
  const Point p = random_point(**f, active, 17);
  ocp::Action& terminal = ocp.problem->terminal();
  terminal.contact() = p.mode;
  const ocp::Dynamics& dyn = terminal.dynamics();
  const ocp::SignalLayout& layout = dyn.signal_layout();
  auto rotation = std::make_unique<ocp::FrameRotation>(layout.contact.frame);
  rotation->set_rotation_reference(
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix());
  rotation->set_weight(3.0);
  ASSERT_TRUE(terminal.add_cost("rotation", std::move(rotation)).has_value());
  const Signal dense = name == "force_feedback" ? Signal::lambda_rate : Signal::lambda;
  for (const bool dense_term : {false, true}) {
    SCOPED_TRACE(dense_term ? "with a term on the dense signal" : "frame and selection terms");
    if (dense_term) {
      auto term = std::make_unique<ocp::SignalRegularisation>(dense, layout[dense].dim);
      term->set_reference(VectorXd::Constant(layout[dense].dim, 10.0));
      term->set_weight(0.5);
      ASSERT_TRUE(terminal.add_cost("dense", std::move(term)).has_value());
    }
    auto data = terminal.make_data();
    terminal.calc(*data, p.x, VectorXd());
    terminal.calc_diff(*data, p.x, VectorXd());
    // The full path: calc and calc_diff of the dynamics, then each term on its signals.
    auto full = dyn.make_data();
    const VectorXd u0 = VectorXd::Zero(dyn.nu());
    dyn.calc(*full, p.mode, p.x, u0);
    dyn.calc_diff(*full, p.mode, p.x, u0);
    VectorXd Lz = VectorXd::Zero(layout.nz());
    MatrixXd Lzz = MatrixXd::Zero(layout.nz(), layout.nz());
    for (std::size_t i = 0; i < terminal.cost_count(); ++i) {
      SCOPED_TRACE(terminal.cost_name(i));
      const ocp::Cost& cost = terminal.cost(i);
      auto cd = cost.make_data(layout);
      cost.calc(*cd, full->signals);
      cost.calc_diff(*cd, full->signals);
      const ocp::CostData& mine = *data->costs[i];
      EXPECT_LT(rel_error(mine.r, cd->r), 1e-12);
      EXPECT_LT(rel_error(mine.R, cd->R), 1e-12) << mine.R - cd->R;
      const VectorXd w2 = cost.weight() * cost.axes_weights().array().square();
      Lz += cd->R.transpose() * w2.cwiseProduct(cd->r);
      Lzz += cd->R.transpose() * w2.asDiagonal() * cd->R;
    }
    EXPECT_LT(rel_error(data->Lz, Lz), 1e-12);
    EXPECT_LT(rel_error(data->Lzz, Lzz), 1e-12);
    // The terminal node's gradient L_x against central differences of its cost.
    const std::vector<testing::NodePoint> points{{p.x, VectorXd(), p.mode}};
    const testing::DerivativeReport report = testing::check_action(terminal, points);
    EXPECT_TRUE(report.passes(1e-6)) << report.to_string(1e-6);
    if (dense_term) {
      EXPECT_GT(data->Fx().cwiseAbs().maxCoeff(), 0.0);
    } else {
      EXPECT_EQ(data->Fx().cwiseAbs().maxCoeff(), 0.0) << "the terminal node computed F_x";
    }
  }
}

// SqpSolver::shift moves the nodes' dynamics data with the iterate, so that the next solve
// evaluates the dynamics only where a node's point or contact mode changed
// (ocp::ActionData::dynamics_point). The warm-started loop must take exactly the iterates of a
// fresh solver started from the same shifted guess (which evaluates everything), also after a
// node's contact anchor moved between two solves.
TEST(WarmStart, ShiftedDynamicsDataGiveTheIteratesOfAFreshSolver) {
  for (const std::string name : {"force_feedback", "classical", "torque_feedback"}) {
    SCOPED_TRACE(name);
    auto f = make_formulation(name, controller_toml(name, "z"));
    ASSERT_TRUE(f.has_value()) << f.error().to_string();
    auto ocp = make_contact_ocp(**f, robot().model, study_q0(), 5, 50.0);
    solver::SqpOptions options;
    options.max_iterations = 8;
    options.kkt_tolerance = 1e-4;
    solver::SqpSolver warm(*ocp.problem, options);
    warm.set_initial_guess(ocp.xs, ocp.us);
    warm.solve();
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 1.0);
    VectorXd x0((*f)->nx());
    int steps = 0;
    for (int i = 0; i < 12; ++i) {
      noisy_next_state(**f, warm.xs()[1], rng, noise, x0);
      ocp.problem->set_x0(x0);
      if (i == 6) ocp.problem->running(2).contact().anchor += Eigen::Vector3d(0.0, 0.0, 1e-3);
      warm.shift();
      solver::SqpSolver fresh(*ocp.problem, options);
      fresh.set_initial_guess(warm.xs(), warm.us());
      const solver::SolveReport& rf = fresh.solve();
      const solver::SolveReport& rw = warm.solve();
      EXPECT_EQ(rw.iterations, rf.iterations);
      EXPECT_EQ(rw.converged, rf.converged);
      EXPECT_EQ(rw.kkt, rf.kkt);
      EXPECT_EQ(rw.cost, rf.cost);
      for (std::size_t k = 0; k < warm.xs().size(); ++k) {
        EXPECT_EQ((warm.xs()[k] - fresh.xs()[k]).cwiseAbs().maxCoeff(), 0.0) << "x_" << k;
      }
      for (std::size_t k = 0; k < warm.us().size(); ++k) {
        EXPECT_EQ((warm.us()[k] - fresh.us()[k]).cwiseAbs().maxCoeff(), 0.0) << "u_" << k;
      }
      steps += rw.iterations;
    }
    EXPECT_GT(steps, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllCases, FormulationDerivatives,
                         ::testing::Combine(::testing::Values("classical", "torque_feedback",
                                                              "force_feedback"),
                                            ::testing::Values("z", "xyz"), ::testing::Bool()),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param) +
                                  (std::get<2>(info.param) ? "_contact" : "_free");
                         });

}  // namespace
}  // namespace ffmpc::test
