#pragma once
// Solver: what solves the NLP of eq. (2) for the controller (docs/architecture.md "Solver").
// A solver is made on one Problem, whose structure is then fixed; between solves the problem's
// x0, weights, references, switches and contact modes may change. Real-time contract: after
// construction, solve(), shift(), set_initial_guess(), set_max_iterations() and the accessors
// allocate nothing on the heap. Solvers register under plugin kind "solver" and are chosen by
// `[controller] solver = "..."`; the factory reads its own keys from the [controller] table.
#include <functional>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/plan.hpp"

namespace ffmpc::plugin {
class Registry;
}

namespace ffmpc::solver {

// One solve: every figure is of the returned iterate except `kkt`, which is the last value
// checked (at the start of the last iteration, i.e. before its step when the iteration limit
// stops the solve). Times are wall-clock seconds.
struct SolveReport {
  bool converged = false;  // KKT <= tolerance was reached
  bool failed = false;     // no step could be computed (e.g. the regularisation exceeded its max)
  int iterations = 0;      // steps taken
  double kkt = 0.0;
  double cost = 0.0;
  double gap_norm = 0.0;  // sum of ||f_k||_1
  int qp_iterations = 0;  // inner QP iterations summed over the solve (0 without constraints)
  double regularisation = 0.0;
  std::vector<double> step_lengths;  // capacity max_iterations; size() == iterations
  double time_derivatives = 0.0;     // problem calc_diff (and the initial projection and calc)
  double time_backward_pass = 0.0;   // the step, the multipliers and the KKT residual
  double time_line_search = 0.0;     // trial rollouts (calc of every node)
  double time_total = 0.0;
};

class Solver {
 public:
  static constexpr std::string_view plugin_kind = "solver";
  static constexpr std::string_view config_table = "controller";
  // `controller` is the [controller] table; the problem must outlive the solver. A factory
  // refuses a problem it cannot solve (e.g. node constraints it does not enforce).
  using Factory =
      std::function<Result<std::unique_ptr<Solver>>(ocp::Problem&, const ConfigView& controller)>;

  virtual ~Solver() = default;

  // Solves from the current iterate (the previous solution, or what set_initial_guess / shift
  // left) at the problem's x0, the state at `start_time` (s), which the plan carries.
  virtual const SolveReport& solve(double start_time) = 0;
  // Warm start for the next MPC cycle: moves the iterate one node earlier (x_k <- x_{k+1},
  // u_k <- u_{k+1}); the last node keeps its value.
  virtual void shift() = 0;
  // Warm start from a given trajectory (N + 1 states, N controls).
  virtual void set_initial_guess(std::span<const Eigen::VectorXd> xs,
                                 std::span<const Eigen::VectorXd> us) = 0;
  // The iteration limit of the next solves (>= 1).
  virtual void set_max_iterations(int iterations) = 0;
  [[nodiscard]] virtual int max_iterations() const = 0;
  // The iterate of the last solve, with its gains.
  [[nodiscard]] virtual const Plan& plan() const = 0;
  [[nodiscard]] virtual const SolveReport& report() const = 0;
};

// Registers the built-in solvers: "sqp" (SqpSolver) and "csqp" (CsqpSolver).
void register_standard_solvers(plugin::Registry& registry);

}  // namespace ffmpc::solver
