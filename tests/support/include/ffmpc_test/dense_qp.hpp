#pragma once
// Reference solutions for the constrained solver's tests.
// - solve_dense_qp: min 1/2 z'Hz + g'z  s.t.  C z = d,  lower <= z <= upper (+-inf where free), a
//   dense convex QP, by a primal-dual interior point whose active set then gets one exact
//   equality-constrained solve (so the result is exact to rounding, not to the barrier's mu).
// - make_dense_qp: the stagewise QP of one SQP iteration of a Problem at (xs, us) as one dense
//   QP over dz = (dx_0, du_0, dx_1, ..., dx_N): Gauss-Newton cost (Lzz, Lz), linearised dynamics
//   with the gaps, the nodes' bounds shifted by the iterate (x_0's bounds and the terminal
//   node's control bounds dropped, as the solver does). Friction cones are not representable.
#include <vector>

#include <Eigen/Core>

#include "ffmpc/ocp/problem.hpp"

namespace ffmpc::test {

struct DenseQp {
  Eigen::MatrixXd H, C;
  Eigen::VectorXd g, d, lower, upper;
};

struct DenseQpSolution {
  Eigen::VectorXd z;
  Eigen::VectorXd y;  // bound multipliers: > 0 at an active upper bound, < 0 at a lower one
  bool converged = false;
  int active = 0;  // active bounds
};

[[nodiscard]] DenseQpSolution solve_dense_qp(const DenseQp& qp);

[[nodiscard]] DenseQp make_dense_qp(ocp::Problem& problem, const std::vector<Eigen::VectorXd>& xs,
                                    const std::vector<Eigen::VectorXd>& us);

// Offsets of node k's dx and du in make_dense_qp's z.
[[nodiscard]] inline int dense_x_offset(const ocp::Problem& p, int k) {
  return k * (p.ndx() + p.nu());
}
[[nodiscard]] inline int dense_u_offset(const ocp::Problem& p, int k) {
  return k * (p.ndx() + p.nu()) + p.ndx();
}

}  // namespace ffmpc::test
