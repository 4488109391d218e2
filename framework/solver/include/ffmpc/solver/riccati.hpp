#pragma once
// One step of the backward Riccati recursion of the SQP (sqp.hpp), as a kernel of its own so that
// the common state/control sizes run with fixed-size Eigen matrices (the products are then
// unrolled at compile time; Eigen's dynamic-size GEMM path pays a large per-call overhead at
// these sizes) and any other size with dynamic matrices. Both compute the same recursion:
//
//   v+   = v_{k+1} + V_{k+1} f_{k+1}
//   Q_x  = L_x + F_xᵀ v+,            Q_u  = L_u + F_uᵀ v+
//   Q_xx = L_xx + F_xᵀ V_{k+1} F_x,  Q_ux = L_ux + F_uᵀ V_{k+1} F_x,
//   Q_uu = L_uu + F_uᵀ V_{k+1} F_u + μ I = L Lᵀ (Cholesky)
//   Z    = L⁻¹ [Q_ux Q_u],  [K_k k_k] = -L⁻ᵀ Z
//   V_k  = sym(Q_xx - Z_xᵀ Z_x) + μ I,  v_k = Q_x - Z_xᵀ z_u
//
// (Z_xᵀ Z_x = Q_uxᵀ Q_uu⁻¹ Q_ux = -Q_uxᵀ K_k, a symmetric rank-nu update computed without
// forming Q_uu⁻¹.) L_xx, L_ux, L_uu, L_x, L_u are the blocks of the node's Gauss-Newton model over
// z = (dx, du) (ActionData::Lzz, Lz); sym(A) = (A + Aᵀ)/2 removes round-off asymmetry.
//
// The kernels allocate nothing; the dynamic one uses the buffers of a RiccatiWorkspace.
#include <Eigen/Core>

namespace ffmpc::solver {

// The inputs of one step at node k. All references must stay valid during the call.
struct RiccatiInput {
  const Eigen::MatrixXd& Lzz;     // nz x nz
  const Eigen::VectorXd& Lz;      // nz
  const Eigen::MatrixXd& Fx;      // ndx x ndx
  const Eigen::MatrixXd& Fu;      // ndx x nu
  const Eigen::VectorXd& f_next;  // the gap f_{k+1}, ndx
  const Eigen::MatrixXd& V_next;  // V_{k+1}, ndx x ndx, symmetric
  const Eigen::VectorXd& v_next;  // v_{k+1}, ndx
  double mu;                      // regularisation added to Q_uu and to V_k's diagonal
};

// The outputs, sized by the caller (ndx x ndx, ndx, nu x ndx, nu).
struct RiccatiOutput {
  Eigen::MatrixXd& V;
  Eigen::VectorXd& v;
  Eigen::MatrixXd& K;
  Eigen::VectorXd& k;
};

// Workspaces of the dynamic-size kernel (allocated by the constructor only).
struct RiccatiWorkspace {
  RiccatiWorkspace(int ndx, int nu);
  Eigen::MatrixXd W;    // V_{k+1} F_x
  Eigen::MatrixXd Y;    // V_{k+1} F_u
  Eigen::MatrixXd Qxx;  // ndx x ndx
  Eigen::MatrixXd Quu;  // nu x nu
  Eigen::MatrixXd Z;    // nu x (ndx + 1): [Q_ux Q_u], then L⁻¹ of it
  Eigen::VectorXd vplus, Qx;
};

// Returns false when Q_uu + μ I is not positive definite (the outputs are then unspecified).
using RiccatiStep = bool (*)(const RiccatiInput&, RiccatiOutput&, RiccatiWorkspace&);

// The dynamic-size kernel (any ndx, nu >= 0).
bool riccati_step_dynamic(const RiccatiInput& in, RiccatiOutput& out, RiccatiWorkspace& ws);
// Which sizes have a fixed-size kernel depends on the ISA, as bench_solver's BM_RiccatiStep
// measures it on each (docs/performance.md, "Riccati step"): with AVX-512 every size below wins;
// with AVX2's 16 vector registers the (q, v, τ) kernels spill and lose, so only the others are
// used; with SSE2 alone (x86-64) most lose by 1.5-3×, so none is.
#if defined(__AVX512F__)
inline constexpr bool kFixedRiccatiKernels = true, kFixedKernelsForTorqueStates = true;
#elif defined(__AVX2__)
inline constexpr bool kFixedRiccatiKernels = true, kFixedKernelsForTorqueStates = false;
#else
inline constexpr bool kFixedRiccatiKernels = false, kFixedKernelsForTorqueStates = false;
#endif
// The fixed-size kernel for (ndx, nu), or nullptr when there is none for these sizes. When
// kFixedRiccatiKernels: for robots of nv = 6 and 7 joints (nu = nv), the formulations' state sizes
// 2 nv ((q, v)), 2 nv + 1 and 2 nv + 3 ((q, v, λ), 1D or 3D force) and, when
// kFixedKernelsForTorqueStates, 3 nv ((q, v, τ)): (12, 13, 15, 18; 6) and (14, 15, 17, 21; 7).
[[nodiscard]] RiccatiStep riccati_step_fixed(int ndx, int nu);
// The fixed-size kernel when there is one, else the dynamic one.
[[nodiscard]] RiccatiStep select_riccati_step(int ndx, int nu);

}  // namespace ffmpc::solver
