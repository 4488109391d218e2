// The built-in solvers as registry entries: "sqp" and "csqp", with their keys of [controller].
#include "ffmpc/plugin/registry.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc/solver/solver.hpp"
#include "ffmpc/solver/sqp.hpp"

namespace ffmpc::solver {

namespace {

// [controller.csqp] qp_max_iterations (100), qp_tolerance (1e-5, absolute and relative), rho (10).
Result<CsqpOptions> read_csqp_options(const ConfigView& c) {
  CsqpOptions qp;
  auto table = c.optional_table("csqp");
  if (!table) return std::unexpected(table.error());
  if (!*table) return qp;
  const ConfigView& t = **table;
  auto iterations = t.get_int("qp_max_iterations", qp.qp_max_iterations, in(1, 100000));
  if (!iterations) return std::unexpected(iterations.error());
  qp.qp_max_iterations = static_cast<int>(*iterations);
  auto tolerance = t.get_double("qp_tolerance", qp.qp_tolerance_abs, positive());
  if (!tolerance) return std::unexpected(tolerance.error());
  qp.qp_tolerance_abs = qp.qp_tolerance_rel = *tolerance;
  auto rho = t.get_double("rho", qp.rho, positive());
  if (!rho) return std::unexpected(rho.error());
  qp.rho = *rho;
  return qp;
}

}  // namespace

void register_standard_solvers(plugin::Registry& registry) {
  registry.add<Solver>(
      "sqp", [](ocp::Problem& problem, const ConfigView& c) -> Result<std::unique_ptr<Solver>> {
        if (c.has("csqp")) {
          return std::unexpected(
              c.error("csqp", "sets the constrained solver's options, but solver = \"sqp\""));
        }
        if (problem.has_constraints()) {
          return fail(ErrorKind::config,
                      "the nodes have constraints ([controller.constraints]) but controller.solver "
                      "= \"sqp\" cannot enforce them; set controller.solver = \"csqp\"");
        }
        auto options = read_sqp_options(c);
        if (!options) return std::unexpected(options.error());
        return std::make_unique<SqpSolver>(problem, *options);
      });
  registry.add<Solver>(
      "csqp", [](ocp::Problem& problem, const ConfigView& c) -> Result<std::unique_ptr<Solver>> {
        auto options = read_sqp_options(c);
        if (!options) return std::unexpected(options.error());
        auto qp = read_csqp_options(c);
        if (!qp) return std::unexpected(qp.error());
        return std::make_unique<CsqpSolver>(problem, *options, *qp);
      });
}

}  // namespace ffmpc::solver
