#pragma once
// Semi-implicit Euler integration of the (q, v) block (eq. 8, 14, 24), shared by the
// formulations: v' = v + Δt q̈, q' = q + Δt v' (q Euclidean: revolute and prismatic joints).
#include <Eigen/Core>

namespace ffmpc::mpc {

// x' (q, v) rows from x's (q, v) and q̈.
inline void semi_implicit_euler(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                const Eigen::Ref<const Eigen::VectorXd>& ddq,
                                Eigen::Ref<Eigen::VectorXd> q_next,
                                Eigen::Ref<Eigen::VectorXd> v_next) {
  v_next = v + dt * ddq;
  q_next = q + dt * v_next;
}

namespace detail {
// Rows [0, nv) and [nv, 2 nv) of each column of `F` set to Δt² a and Δt a, a that column of `ddq`
// (one pass per column: these blocks are a few rows high, and Eigen's block assignments cost
// more in set-up than in arithmetic).
inline void semi_implicit_euler_columns(double dt, const Eigen::Ref<const Eigen::MatrixXd>& ddq,
                                        Eigen::Ref<Eigen::MatrixXd> F) {
  const Eigen::Index nv = ddq.rows();
  const double dt2 = dt * dt;
  for (Eigen::Index j = 0; j < ddq.cols(); ++j) {
    const double* a = ddq.data() + j * ddq.outerStride();
    double* fq = F.data() + j * F.outerStride();
    double* fv = fq + nv;
    for (Eigen::Index i = 0; i < nv; ++i) {
      fv[i] = dt * a[i];
      fq[i] = dt2 * a[i];
    }
  }
}
}  // namespace detail

// The (q, v) rows of F_x and F_u from ∂q̈/∂x (nv x ndx) and ∂q̈/∂u (nv x nu); q and v are the
// first two blocks of x: ∂v'/∂· = [0 I 0] + Δt ∂q̈/∂·, ∂q'/∂· = [I 0 0] + Δt ∂v'/∂·.
inline void semi_implicit_euler_derivatives(double dt,
                                            const Eigen::Ref<const Eigen::MatrixXd>& ddq_dx,
                                            const Eigen::Ref<const Eigen::MatrixXd>& ddq_du,
                                            Eigen::Ref<Eigen::MatrixXd> Fx,
                                            Eigen::Ref<Eigen::MatrixXd> Fu) {
  detail::semi_implicit_euler_columns(dt, ddq_dx, Fx);
  // The identities: ∂v'/∂v += I, ∂q'/∂v += Δt I, ∂q'/∂q += I.
  const Eigen::Index nv = ddq_dx.rows();
  for (Eigen::Index i = 0; i < nv; ++i) {
    Fx(nv + i, nv + i) += 1.0;
    Fx(i, nv + i) += dt;
    Fx(i, i) += 1.0;
  }
  detail::semi_implicit_euler_columns(dt, ddq_du, Fu);
}

}  // namespace ffmpc::mpc
