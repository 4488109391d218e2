#include "ffmpc/solver/riccati.hpp"

#include <array>
#include <cassert>
#include <utility>

#include <Eigen/Cholesky>

namespace ffmpc::solver {

RiccatiWorkspace::RiccatiWorkspace(int ndx, int nu)
    : W(Eigen::MatrixXd::Zero(ndx, ndx)),
      Y(Eigen::MatrixXd::Zero(ndx, nu)),
      Qxx(Eigen::MatrixXd::Zero(ndx, ndx)),
      Quu(Eigen::MatrixXd::Zero(nu, nu)),
      Z(Eigen::MatrixXd::Zero(nu, ndx + 1)),
      vplus(Eigen::VectorXd::Zero(ndx)),
      Qx(Eigen::VectorXd::Zero(ndx)) {}

namespace {

void check_sizes(const RiccatiInput& in, const RiccatiOutput& out, int ndx, int nu) {
  assert(in.Lzz.rows() == ndx + nu && in.Lzz.cols() == ndx + nu && in.Lz.size() == ndx + nu);
  assert(in.Fx.rows() == ndx && in.Fx.cols() == ndx && in.Fu.rows() == ndx && in.Fu.cols() == nu);
  assert(in.f_next.size() == ndx && in.V_next.rows() == ndx && in.V_next.cols() == ndx &&
         in.v_next.size() == ndx);
  assert(out.V.rows() == ndx && out.V.cols() == ndx && out.v.size() == ndx && out.K.rows() == nu &&
         out.K.cols() == ndx && out.k.size() == nu);
  (void)in;
  (void)out;
  (void)ndx;
  (void)nu;
}

// Fixed sizes. Every product is C = A B with A column-major and its rows padded with zeros to
// whole SIMD packets (PX, PU), B read by coefficient: a column of C is a sum of whole-packet
// multiply-adds over the (unpadded) inner dimension, and JB columns are formed together so that
// their JB x (rows / packet) chains are independent. (Eigen's lazy product at these sizes forms
// one column packet at a time, a chain of dependent multiply-adds as long as the inner
// dimension: latency-bound, and it ran the padded 16 x 16 x 16 product for 13 states.) The
// inner and column dimensions are the true NX and NU, so the padding costs only rows of zeros.
constexpr int kPacket = Eigen::internal::packet_traits<double>::size;

constexpr int padded_to(int n, int multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

// Columns [j, j + JB) of C = A[:, 0..K) B[0..K, :): JB columns formed together, so that the
// JB x (M / packet) multiply-add chains are independent and overlap.
template <int JB, int K, class MatA, class MatB, class MatC>
inline void mul_block(const MatA& A, const MatB& B, MatC& C, int j) {
  using Col = Eigen::Matrix<double, MatA::RowsAtCompileTime, 1>;
  std::array<Col, JB> c;
  for (int jj = 0; jj < JB; ++jj) c[jj] = A.col(0) * B(0, j + jj);
  for (int k = 1; k < K; ++k) {
    const Col a = A.col(k);
    for (int jj = 0; jj < JB; ++jj) c[jj] += a * B(k, j + jj);
  }
  for (int jj = 0; jj < JB; ++jj) C.col(j + jj) = c[jj];
}

// Columns formed together for C of M rows, so that their accumulators fill the register file
// without spilling: with AVX-512's 32 registers 8-9 packets; with AVX2's 16, 8-12 (four columns
// of 16 rows, 16 accumulators, spilled: BM_RiccatiStep (13, 6) ran 1.7x slower).
constexpr int column_block(int M) {
  if (kPacket >= 8) return M <= 8 ? 8 : (M <= 16 ? 4 : (M <= 24 ? 3 : 2));
  const int packets = M / kPacket;
  return packets <= 1 ? 8 : (packets <= 3 ? 4 : 2);
}

// C[:, 0..N) = A[:, 0..K) B[0..K, 0..N), A column-major with M rows (padded to whole SIMD
// packets), B read by coefficient.
template <int K, int N, class MatA, class MatB, class MatC>
inline void mul_into(const MatA& A, const MatB& B, MatC& C) {
  constexpr int M = MatA::RowsAtCompileTime;
  constexpr int JB = column_block(M);
  int j = 0;
  for (; j + JB <= N; j += JB) mul_block<JB, K>(A, B, C, j);
  if constexpr (N % JB != 0) mul_block<N % JB, K>(A, B, C, j);
}

template <int NX, int NU>
bool riccati_step_fixed_impl(const RiccatiInput& in, RiccatiOutput& out, RiccatiWorkspace& /*ws*/) {
  constexpr int NZ = NX + NU;
  constexpr int PX = padded_to(NX, kPacket);  // rows of the state-side operands
  constexpr int PU = padded_to(NU, kPacket);  // rows of the control-side operands
  check_sizes(in, out, NX, NU);
  const Eigen::Map<const Eigen::Matrix<double, NZ, NZ>> L(in.Lzz.data());
  const Eigen::Map<const Eigen::Matrix<double, NZ, 1>> l(in.Lz.data());
  const Eigen::Map<const Eigen::Matrix<double, NX, NX>> Fx(in.Fx.data());
  const Eigen::Map<const Eigen::Matrix<double, NX, NU>> Fu(in.Fu.data());
  const Eigen::Map<const Eigen::Matrix<double, NX, 1>> f(in.f_next.data());

  // Left operands, rows padded with zeros: V_{k+1}, F_xᵀ, F_uᵀ.
  Eigen::Matrix<double, PX, NX> Vn = Eigen::Matrix<double, PX, NX>::Zero();
  Vn.template topRows<NX>() = Eigen::Map<const Eigen::Matrix<double, NX, NX>>(in.V_next.data());
  Eigen::Matrix<double, PX, NX> FxT = Eigen::Matrix<double, PX, NX>::Zero();
  FxT.template topRows<NX>() = Fx.transpose();
  Eigen::Matrix<double, PU, NX> FuT = Eigen::Matrix<double, PU, NX>::Zero();
  FuT.template topRows<NU>() = Fu.transpose();

  // B = V_{k+1} [F_x F_u f] + [0 0 v_{k+1}] = [W Y v+].
  Eigen::Matrix<double, PX, NX + NU + 1> B;
  {
    Eigen::Matrix<double, NX, NX + NU + 1> rhs;
    rhs.template leftCols<NX>() = Fx;
    rhs.template middleCols<NU>(NX) = Fu;
    rhs.col(NX + NU) = f;
    mul_into<NX, NX + NU + 1>(Vn, rhs, B);
  }
  B.col(NX + NU).template head<NX>() +=
      Eigen::Map<const Eigen::Matrix<double, NX, 1>>(in.v_next.data());
  // F_xᵀ B = [Q_xx  Q_uxᵀ  Q_x] - L terms, F_uᵀ [Y v+] = [Q_uu Q_u] - L terms.
  Eigen::Matrix<double, PX, NX + NU + 1> Qx_all;
  mul_into<NX, NX + NU + 1>(FxT, B, Qx_all);
  Eigen::Matrix<double, PU, NU + 1> Qu_all;
  const auto BY = B.template rightCols<NU + 1>();
  mul_into<NX, NU + 1>(FuT, BY, Qu_all);

  Eigen::Matrix<double, NU, NU> Quu =
      L.template bottomRightCorner<NU, NU>() + Qu_all.template topLeftCorner<NU, NU>();
  Quu.diagonal().array() += in.mu;
  // Z = [Q_ux Q_u], row-major: row i is column i of Q_uxᵀ (then Q_u,i), and the substitutions
  // below combine whole rows.
  Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor> Z;
  Z.template leftCols<NX>() =
      Qx_all.template block<NX, NU>(0, NX).transpose() + L.template bottomLeftCorner<NU, NX>();
  Z.col(NX) = l.template tail<NU>() + Qu_all.template block<NU, 1>(0, NU);

  const Eigen::LLT<Eigen::Matrix<double, NU, NU>> llt(Quu);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, NU, NU>& C = llt.matrixLLT();  // L in the lower triangle
  for (int i = 0; i < NU; ++i) {
    for (int j = 0; j < i; ++j) Z.row(i) -= C(i, j) * Z.row(j);
    Z.row(i) /= C(i, i);
  }
  Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor> G = Z;
  for (int i = NU - 1; i >= 0; --i) {
    for (int j = i + 1; j < NU; ++j) G.row(i) -= C(j, i) * G.row(j);
    G.row(i) /= C(i, i);
  }
  Eigen::Map<Eigen::Matrix<double, NU, NX>>(out.K.data()) = -G.template leftCols<NX>();
  Eigen::Map<Eigen::Matrix<double, NU, 1>>(out.k.data()) = -G.col(NX);

  // Zxᵀ (rows padded) as the left operand of V = Q_xx - Zxᵀ Zx and v = Q_x - Zxᵀ z_u.
  Eigen::Matrix<double, PX, NU> ZxT = Eigen::Matrix<double, PX, NU>::Zero();
  ZxT.template topRows<NX>() = Z.template leftCols<NX>().transpose();
  Eigen::Matrix<double, PX, NX + 1> ZZ;
  mul_into<NU, NX + 1>(ZxT, Z, ZZ);
  const auto Qxx = Qx_all.template topLeftCorner<NX, NX>();
  Eigen::Map<Eigen::Matrix<double, NX, 1>>(out.v.data()) =
      l.template head<NX>() + Qx_all.template block<NX, 1>(0, NX + NU) -
      ZZ.template block<NX, 1>(0, NX);
  const Eigen::Matrix<double, NX, NX> V =
      L.template topLeftCorner<NX, NX>() + Qxx - ZZ.template topLeftCorner<NX, NX>();
  Eigen::Map<Eigen::Matrix<double, NX, NX>> Vout(out.V.data());
  Vout = 0.5 * (V + V.transpose());
  Vout.diagonal().array() += in.mu;
  return true;
}

// The fixed-size kernels compiled: for each robot size nv of kFixedDofs (nu = nv), the state sizes
// of the three formulations, (q, v), (q, v, λ) with a 1D or a 3D force and (q, v, τ).
constexpr std::array kFixedDofs{6, 7};

constexpr std::array<int, 4> formulation_state_sizes(int nv) {
  return {2 * nv, 2 * nv + 1, 2 * nv + 3, 3 * nv};
}

struct FixedKernel {
  int ndx;
  int nu;
  RiccatiStep step;
};

template <int NX, int NU>
constexpr FixedKernel fixed_kernel() {
  return {NX, NU, &riccati_step_fixed_impl<NX, NU>};
}

template <int NV>
constexpr std::array<FixedKernel, 4> fixed_kernels_of_dof() {
  constexpr std::array<int, 4> s = formulation_state_sizes(NV);
  return {fixed_kernel<s[0], NV>(), fixed_kernel<s[1], NV>(), fixed_kernel<s[2], NV>(),
          fixed_kernel<s[3], NV>()};
}

template <std::size_t... I>
constexpr auto fixed_kernel_table(std::index_sequence<I...>) {
  return std::array{fixed_kernels_of_dof<kFixedDofs[I]>()...};
}

constexpr auto kFixedKernels = fixed_kernel_table(std::make_index_sequence<kFixedDofs.size()>{});

}  // namespace

bool riccati_step_dynamic(const RiccatiInput& in, RiccatiOutput& out, RiccatiWorkspace& ws) {
  const auto ndx = static_cast<int>(in.Fx.rows());
  const auto nu = static_cast<int>(in.Fu.cols());
  check_sizes(in, out, ndx, nu);
  assert(ws.W.rows() == ndx && ws.Quu.rows() == nu);
  ws.vplus = in.v_next;
  ws.vplus.noalias() += in.V_next * in.f_next;
  ws.W.noalias() = in.V_next * in.Fx;
  ws.Y.noalias() = in.V_next * in.Fu;
  ws.Qx = in.Lz.head(ndx);
  ws.Qx.noalias() += in.Fx.transpose() * ws.vplus;
  ws.Qxx = in.Lzz.topLeftCorner(ndx, ndx);
  ws.Qxx.noalias() += in.Fx.transpose() * ws.W;
  ws.Quu = in.Lzz.bottomRightCorner(nu, nu);
  ws.Quu.noalias() += in.Fu.transpose() * ws.Y;
  ws.Quu.diagonal().array() += in.mu;
  ws.Z.leftCols(ndx) = in.Lzz.bottomLeftCorner(nu, ndx);
  ws.Z.leftCols(ndx).noalias() += in.Fu.transpose() * ws.W;
  ws.Z.col(ndx) = in.Lz.tail(nu);
  ws.Z.col(ndx).noalias() += in.Fu.transpose() * ws.vplus;

  // In-place Cholesky of Q_uu (its lower triangle becomes L): no allocation.
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(ws.Quu);
  if (llt.info() != Eigen::Success) return false;
  llt.matrixL().solveInPlace(ws.Z);
  // v_k = Q_x - Z_xᵀ z_u, V_k = Q_xx - Z_xᵀ Z_x, from Z = L⁻¹ [Q_ux Q_u] before the second solve.
  out.v = ws.Qx;
  out.v.noalias() -= ws.Z.leftCols(ndx).transpose() * ws.Z.col(ndx);
  ws.Qxx.noalias() -= ws.Z.leftCols(ndx).transpose() * ws.Z.leftCols(ndx);
  llt.matrixU().solveInPlace(ws.Z);
  out.K = -ws.Z.leftCols(ndx);
  out.k = -ws.Z.col(ndx);
  out.V = 0.5 * (ws.Qxx + ws.Qxx.transpose());
  out.V.diagonal().array() += in.mu;
  return true;
}

RiccatiStep riccati_step_fixed(int ndx, int nu) {
  if (!kFixedRiccatiKernels) return nullptr;
  for (const auto& of_dof : kFixedKernels) {
    for (const FixedKernel& kernel : of_dof) {
      if (!kFixedKernelsForTorqueStates && kernel.ndx == 3 * kernel.nu) continue;
      if (kernel.ndx == ndx && kernel.nu == nu) return kernel.step;
    }
  }
  return nullptr;
}

RiccatiStep select_riccati_step(int ndx, int nu) {
  const RiccatiStep fixed = riccati_step_fixed(ndx, nu);
  return fixed != nullptr ? fixed : &riccati_step_dynamic;
}

}  // namespace ffmpc::solver
