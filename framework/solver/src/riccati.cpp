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

// Fixed sizes. The state dimension is padded with zeros to PX, a multiple of 4, so that a column
// is whole SIMD packets (unpadded, 13 and 15 states took twice the time of 16 and hardly less than
// the dynamic kernel); the zero rows and columns change no entry of the NX x NX results. Up to
// kMaxUnrolledStates padded states every product is Eigen's coefficient-based (lazy) product,
// unrolled for the sizes; above, Eigen no longer unrolls it (EIGEN_UNROLLING_LIMIT) and evaluates
// it coefficient by coefficient, slower than the dynamic kernel (17, 18, 21 states), so the
// products are sums of whole columns instead (`product`). Transposed factors are copied first so
// that each product reads column-major operands.
constexpr int padded_states(int nx) {
  return (nx + 3) / 4 * 4;
}
constexpr int kMaxUnrolledStates = 16;

// a b: Eigen's lazy product when `Unrolled`, else column j of the result is sum_k a.col(k) b(k, j),
// one vectorised column operation per term.
template <bool Unrolled, class A, class B>
auto product(const A& a, const B& b) {
  if constexpr (Unrolled) {
    return a.lazyProduct(b);
  } else {
    Eigen::Matrix<double, A::RowsAtCompileTime, B::ColsAtCompileTime> c;
    for (int j = 0; j < B::ColsAtCompileTime; ++j) {
      c.col(j) = a.col(0) * b(0, j);
      for (int k = 1; k < A::ColsAtCompileTime; ++k) c.col(j) += a.col(k) * b(k, j);
    }
    return c;
  }
}

template <int NX, int NU>
bool riccati_step_fixed_impl(const RiccatiInput& in, RiccatiOutput& out, RiccatiWorkspace& /*ws*/) {
  constexpr int NZ = NX + NU;
  constexpr int PX = padded_states(NX);
  constexpr bool U = PX <= kMaxUnrolledStates;
  using MatXX = Eigen::Matrix<double, PX, PX>;
  using MatXU = Eigen::Matrix<double, PX, NU>;
  using MatUX = Eigen::Matrix<double, NU, PX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using VecX = Eigen::Matrix<double, PX, 1>;
  check_sizes(in, out, NX, NU);

  const Eigen::Map<const Eigen::Matrix<double, NZ, NZ>> L(in.Lzz.data());
  const Eigen::Map<const Eigen::Matrix<double, NZ, 1>> l(in.Lz.data());
  // The padded inputs: F_x, F_u, V_{k+1}, v_{k+1}, f_{k+1} with zeros beyond NX.
  MatXX Fx = MatXX::Zero();
  Fx.template topLeftCorner<NX, NX>() =
      Eigen::Map<const Eigen::Matrix<double, NX, NX>>(in.Fx.data());
  MatXU Fu = MatXU::Zero();
  Fu.template topRows<NX>() = Eigen::Map<const Eigen::Matrix<double, NX, NU>>(in.Fu.data());
  MatXX Vn = MatXX::Zero();
  Vn.template topLeftCorner<NX, NX>() =
      Eigen::Map<const Eigen::Matrix<double, NX, NX>>(in.V_next.data());
  VecX vn = VecX::Zero();
  vn.template head<NX>() = Eigen::Map<const Eigen::Matrix<double, NX, 1>>(in.v_next.data());
  VecX f = VecX::Zero();
  f.template head<NX>() = Eigen::Map<const Eigen::Matrix<double, NX, 1>>(in.f_next.data());

  const VecX vplus = vn + product<U>(Vn, f);
  const MatXX FxT = Fx.transpose();
  const MatUX FuT = Fu.transpose();
  const MatXX W = product<U>(Vn, Fx);  // V F_x
  const MatXU Y = product<U>(Vn, Fu);  // V F_u
  VecX Qx = product<U>(FxT, vplus);
  Qx.template head<NX>() += l.template head<NX>();
  MatXX Qxx = product<U>(FxT, W);
  Qxx.template topLeftCorner<NX, NX>() += L.template topLeftCorner<NX, NX>();
  MatUU Quu = L.template bottomRightCorner<NU, NU>() + product<U>(FuT, Y);
  Quu.diagonal().array() += in.mu;
  // Z is row-major: the substitutions below combine whole rows (vectorised, unrolled).
  Eigen::Matrix<double, NU, PX + 1, Eigen::RowMajor> Z;
  Z.template leftCols<PX>() = product<U>(FuT, W);
  Z.template leftCols<NX>() += L.template bottomLeftCorner<NU, NX>();
  Z.col(PX) = l.template tail<NU>() + product<U>(FuT, vplus);

  const Eigen::LLT<MatUU> llt(Quu);
  if (llt.info() != Eigen::Success) return false;
  const MatUU& C = llt.matrixLLT();  // L in the lower triangle
  // Z = L⁻¹ [Q_ux Q_u] (forward substitution), then G = L⁻ᵀ Z = Q_uu⁻¹ [Q_ux Q_u].
  for (int i = 0; i < NU; ++i) {
    for (int j = 0; j < i; ++j) Z.row(i) -= C(i, j) * Z.row(j);
    Z.row(i) /= C(i, i);
  }
  Eigen::Matrix<double, NU, PX + 1, Eigen::RowMajor> G = Z;
  for (int i = NU - 1; i >= 0; --i) {
    for (int j = i + 1; j < NU; ++j) G.row(i) -= C(j, i) * G.row(j);
    G.row(i) /= C(i, i);
  }
  Eigen::Map<Eigen::Matrix<double, NU, NX>>(out.K.data()) = -G.template leftCols<NX>();
  Eigen::Map<Eigen::Matrix<double, NU, 1>>(out.k.data()) = -G.col(PX);

  const auto Zx = Z.template leftCols<PX>();
  const auto ZxT = Zx.transpose();
  const VecX v = Qx - product<U>(ZxT, Z.col(PX));
  Eigen::Map<Eigen::Matrix<double, NX, 1>>(out.v.data()) = v.template head<NX>();
  const MatXX V = Qxx - product<U>(ZxT, Zx);
  const auto Vx = V.template topLeftCorner<NX, NX>();
  Eigen::Map<Eigen::Matrix<double, NX, NX>> Vout(out.V.data());
  Vout = 0.5 * (Vx + Vx.transpose());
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
  for (const auto& of_dof : kFixedKernels) {
    for (const FixedKernel& kernel : of_dof) {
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
