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

// The (q, v) rows of F_x and F_u from ∂q̈/∂x (nv x ndx) and ∂q̈/∂u (nv x nu); q and v are the
// first two blocks of x: ∂v'/∂· = [0 I 0] + Δt ∂q̈/∂·, ∂q'/∂· = [I 0 0] + Δt ∂v'/∂·.
inline void semi_implicit_euler_derivatives(double dt,
                                            const Eigen::Ref<const Eigen::MatrixXd>& ddq_dx,
                                            const Eigen::Ref<const Eigen::MatrixXd>& ddq_du,
                                            Eigen::Ref<Eigen::MatrixXd> Fx,
                                            Eigen::Ref<Eigen::MatrixXd> Fu) {
  const Eigen::Index nv = ddq_dx.rows();
  auto Fv_x = Fx.middleRows(nv, nv);
  Fv_x = dt * ddq_dx;
  Fv_x.diagonal(nv).array() += 1.0;
  auto Fq_x = Fx.topRows(nv);
  Fq_x = dt * Fv_x;
  Fq_x.diagonal().array() += 1.0;
  Fu.middleRows(nv, nv) = dt * ddq_du;
  Fu.topRows(nv) = (dt * dt) * ddq_du;
}

}  // namespace ffmpc::mpc
