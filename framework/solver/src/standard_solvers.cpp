// The built-in solvers as registry entries: "sqp" and "csqp", with their keys of [controller].
#include <optional>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc/solver/solver.hpp"
#include "ffmpc/solver/sqp.hpp"

namespace ffmpc::solver {

namespace {

// [controller.csqp].
struct CsqpKeys {
  int qp_max_iterations = 100;
  double qp_tolerance = 1e-5;
  double rho = 10.0;
  static void declare(Declaration<CsqpKeys>& d) {
    d.key("qp_max_iterations", &CsqpKeys::qp_max_iterations)
        .bounds(in(1, 100000))
        .doc("inner (augmented Lagrangian) iterations per SQP iteration");
    d.key("qp_tolerance", &CsqpKeys::qp_tolerance)
        .bounds(positive())
        .doc("the QP's primal and dual tolerance, absolute and relative");
    d.key("rho", &CsqpKeys::rho).bounds(positive()).doc("penalty of the active rows");
  }
};

struct CsqpTable {
  std::optional<CsqpKeys> csqp;
  static void declare(Declaration<CsqpTable>& d) {
    d.key("csqp", &CsqpTable::csqp).doc("the constrained QP's options");
  }
};

Result<CsqpOptions> read_csqp_options(const ConfigView& c) {
  const CsqpKeys keys = FFMPC_TRY(parse<CsqpTable>(c)).csqp.value_or(CsqpKeys{});
  CsqpOptions qp;
  qp.qp_max_iterations = keys.qp_max_iterations;
  qp.qp_tolerance_abs = qp.qp_tolerance_rel = keys.qp_tolerance;
  qp.rho = keys.rho;
  return qp;
}

KeyList csqp_keys() {
  KeyList out = sqp_option_keys();
  for (KeyInfo& k : keys<CsqpTable>()) out.push_back(std::move(k));
  return out;
}

}  // namespace

void register_standard_solvers(plugin::Registry& registry) {
  registry.add<Solver>(
      "sqp",
      [](ocp::Problem& problem, const ConfigView& c) -> Result<std::unique_ptr<Solver>> {
        if (c.has("csqp")) {
          return std::unexpected(
              c.error("csqp", "sets the constrained solver's options, but solver = \"sqp\""));
        }
        if (problem.has_constraints()) {
          return fail(ErrorKind::config,
                      "the nodes have constraints ([controller.constraints]) but controller.solver "
                      "= \"sqp\" cannot enforce them; set controller.solver = \"csqp\"");
        }
        return std::make_unique<SqpSolver>(problem, FFMPC_TRY(read_sqp_options(c)));
      },
      sqp_option_keys());
  registry.add<Solver>(
      "csqp",
      [](ocp::Problem& problem, const ConfigView& c) -> Result<std::unique_ptr<Solver>> {
        const SqpOptions options = FFMPC_TRY(read_sqp_options(c));
        return std::make_unique<CsqpSolver>(problem, options, FFMPC_TRY(read_csqp_options(c)));
      },
      csqp_keys());
}

}  // namespace ffmpc::solver
