// The SQP of ffmpc/solver/sqp.hpp with a backtracking search on the l1 merit function
//     phi(alpha) = cost(alpha) + penalty * ||gaps(alpha)||_1
// in place of the filter: the first alpha = 1, 1/2, .., 2^-(steps - 1) with phi(alpha) < phi(0).
// The iterate (SqpIterate), the Riccati step (RiccatiBackwardPass) and the outer loop (run_sqp)
// are the framework's; only the LineSearch is this plugin's.
// Keys: those of "sqp" in [controller], and [controller.sqp_merit] penalty (declared below).
#include <cmath>
#include <memory>
#include <optional>
#include <span>

#include "ffmpc/core/parameters.hpp"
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

// [controller.sqp_merit].
struct MeritKeys {
  double penalty = 100.0;
  static void declare(ffmpc::Declaration<MeritKeys>& d) {
    d.key("penalty", &MeritKeys::penalty)
        .bounds(ffmpc::positive())
        .doc("l1 merit's penalty on the gaps");
  }
};
struct MeritTable {
  std::optional<MeritKeys> sqp_merit;
  static void declare(ffmpc::Declaration<MeritTable>& d) {
    d.key("sqp_merit", &MeritTable::sqp_merit).doc("the merit line search's options");
  }
};

Result<std::unique_ptr<ffmpc::solver::Solver>> make_merit_sqp(ffmpc::ocp::Problem& problem,
                                                              const ConfigView& controller) {
  if (problem.has_constraints()) {
    return ffmpc::fail(ffmpc::ErrorKind::config,
                       "solver 'sqp_merit' cannot enforce the nodes' constraints; use \"csqp\"");
  }
  const ffmpc::solver::SqpOptions options = FFMPC_TRY(ffmpc::solver::read_sqp_options(controller));
  const MeritKeys merit =
      FFMPC_TRY(ffmpc::parse<MeritTable>(controller)).sqp_merit.value_or(MeritKeys{});
  return std::make_unique<MeritSqp>(problem, options, merit.penalty);
}

// The solver's keys: the SQP's of [controller] and its own table.
ffmpc::KeyList merit_keys() {
  ffmpc::KeyList out = ffmpc::solver::sqp_option_keys();
  for (ffmpc::KeyInfo& k : ffmpc::keys<MeritTable>()) out.push_back(std::move(k));
  return out;
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::solver::Solver>("sqp_merit", make_merit_sqp, merit_keys());
}

}  // namespace
}  // namespace sqp_merit

FFMPC_PLUGIN("1.0.0", sqp_merit::register_factories)
