// The SQP of ffmpc/solver/sqp.hpp with a backtracking search on the l1 merit function
//     phi(alpha) = cost(alpha) + penalty * ||gaps(alpha)||_1
// in place of the filter: the first alpha = 1, 1/2, .., 2^-(steps - 1) with phi(alpha) < phi(0).
// The iterate (SqpIterate), the Riccati step (RiccatiBackwardPass) and the outer loop (run_sqp)
// are the framework's; only the LineSearch is this plugin's.
// Keys of [controller]: max_iterations, kkt_tolerance (as "sqp"); [controller.sqp_merit]
// penalty (> 0, default 100).
#include <cmath>
#include <memory>
#include <span>

#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/solver/backward_pass.hpp"
#include "ffmpc/solver/line_search.hpp"
#include "ffmpc/solver/solver.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc/solver/sqp_iterate.hpp"

namespace sqp_merit {
namespace {

using ffmpc::ConfigView;
using ffmpc::Result;
using ffmpc::solver::BackwardPass;
using ffmpc::solver::Merit;
using ffmpc::solver::SqpIterate;

class MeritLineSearch final : public ffmpc::solver::LineSearch {
 public:
  MeritLineSearch(double penalty, int steps) : penalty_(penalty), steps_(steps) {}

  void start(const SqpIterate& /*it*/) override {}

  double search(SqpIterate& it, const BackwardPass& step) override {
    const double phi0 = merit(it.merit);
    double alpha = 1.0;
    for (int n = 0; n < steps_; ++n, alpha *= 0.5) {
      const Merit trial = it.try_step(alpha, step);
      if (std::isfinite(merit(trial)) && merit(trial) < phi0) {
        it.accept_trial(trial);
        return alpha;
      }
    }
    it.reject_trials();
    return 0.0;
  }

 private:
  [[nodiscard]] double merit(const Merit& m) const { return m.cost + penalty_ * m.gap_norm; }

  double penalty_;
  int steps_;
};

class MeritSqp final : public ffmpc::solver::Solver {
 public:
  MeritSqp(ffmpc::ocp::Problem& problem, const ffmpc::solver::SqpOptions& options, double penalty)
      : it_(problem, options), step_(it_), search_(penalty, options.line_search_steps) {}

  const ffmpc::solver::SolveReport& solve(double start_time) override {
    return ffmpc::solver::run_sqp(it_, step_, search_, start_time);
  }
  void shift() override { it_.shift(); }
  void set_initial_guess(std::span<const Eigen::VectorXd> xs,
                         std::span<const Eigen::VectorXd> us) override {
    it_.set_initial_guess(xs, us);
  }
  void set_max_iterations(int iterations) override { it_.set_max_iterations(iterations); }
  [[nodiscard]] int max_iterations() const override { return it_.options.max_iterations; }
  [[nodiscard]] const ffmpc::solver::Plan& plan() const override { return it_.plan; }
  [[nodiscard]] const ffmpc::solver::SolveReport& report() const override { return it_.report; }

 private:
  SqpIterate it_;
  ffmpc::solver::RiccatiBackwardPass step_;
  MeritLineSearch search_;
};

Result<std::unique_ptr<ffmpc::solver::Solver>> make_merit_sqp(ffmpc::ocp::Problem& problem,
                                                              const ConfigView& controller) {
  if (problem.has_constraints()) {
    return ffmpc::fail(ffmpc::ErrorKind::config,
                       "solver 'sqp_merit' cannot enforce the nodes' constraints; use \"csqp\"");
  }
  auto options = ffmpc::solver::read_sqp_options(controller);
  if (!options) return std::unexpected(std::move(options.error()));
  double penalty = 100.0;
  auto table = controller.optional_table("sqp_merit");
  if (!table) return std::unexpected(std::move(table.error()));
  if (*table) {
    auto p = (*table)->get_double("penalty", penalty, ffmpc::positive());
    if (!p) return std::unexpected(std::move(p.error()));
    penalty = *p;
  }
  return std::make_unique<MeritSqp>(problem, *options, penalty);
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::solver::Solver>("sqp_merit", make_merit_sqp);
}

}  // namespace
}  // namespace sqp_merit

FFMPC_PLUGIN("1.0.0", sqp_merit::register_factories)
