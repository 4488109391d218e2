#include "ffmpc/solver/riccati.hpp"

#include <cassert>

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

// Fixed sizes: every product is Eigen's coefficient-based (lazy) product, unrolled for the sizes;
// transposed factors are copied first so that each product reads column-major operands.
template <int NX, int NU>
bool riccati_step_fixed_impl(const RiccatiInput& in, RiccatiOutput& out, RiccatiWorkspace& /*ws*/) {
  constexpr int NZ = NX + NU;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  check_sizes(in, out, NX, NU);

  const Eigen::Map<const Eigen::Matrix<double, NZ, NZ>> L(in.Lzz.data());
  const Eigen::Map<const Eigen::Matrix<double, NZ, 1>> l(in.Lz.data());
  const Eigen::Map<const MatXX> Fx(in.Fx.data());
  const Eigen::Map<const MatXU> Fu(in.Fu.data());
  const Eigen::Map<const MatXX> Vn(in.V_next.data());
  const Eigen::Map<const VecX> vn(in.v_next.data());
  const Eigen::Map<const VecX> f(in.f_next.data());

  const VecX vplus = vn + Vn.lazyProduct(f);
  const MatXX FxT = Fx.transpose();
  const MatUX FuT = Fu.transpose();
  const MatXX W = Vn.lazyProduct(Fx);  // V F_x
  const MatXU Y = Vn.lazyProduct(Fu);  // V F_u
  const VecX Qx = l.template head<NX>() + FxT.lazyProduct(vplus);
  const MatXX Qxx = L.template topLeftCorner<NX, NX>() + FxT.lazyProduct(W);
  MatUU Quu = L.template bottomRightCorner<NU, NU>() + FuT.lazyProduct(Y);
  Quu.diagonal().array() += in.mu;
  // Z is row-major: the substitutions below combine whole rows (vectorised, unrolled).
  Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor> Z;
  Z.template leftCols<NX>() = L.template bottomLeftCorner<NU, NX>() + FuT.lazyProduct(W);
  Z.col(NX) = l.template tail<NU>() + FuT.lazyProduct(vplus);

  const Eigen::LLT<MatUU> llt(Quu);
  if (llt.info() != Eigen::Success) return false;
  const MatUU& C = llt.matrixLLT();  // L in the lower triangle
  // Z = L⁻¹ [Q_ux Q_u] (forward substitution), then G = L⁻ᵀ Z = Q_uu⁻¹ [Q_ux Q_u].
  for (int i = 0; i < NU; ++i) {
    for (int j = 0; j < i; ++j) Z.row(i) -= C(i, j) * Z.row(j);
    Z.row(i) /= C(i, i);
  }
  Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor> G = Z;
  for (int i = NU - 1; i >= 0; --i) {
    for (int j = i + 1; j < NU; ++j) G.row(i) -= C(j, i) * G.row(j);
    G.row(i) /= C(i, i);
  }
  Eigen::Map<MatUX>(out.K.data()) = -G.template leftCols<NX>();
  Eigen::Map<VecU>(out.k.data()) = -G.col(NX);

  const auto Zx = Z.template leftCols<NX>();
  const auto ZxT = Zx.transpose();
  Eigen::Map<VecX>(out.v.data()) = Qx - ZxT.lazyProduct(Z.col(NX));
  MatXX V = Qxx - ZxT.lazyProduct(Zx);
  Eigen::Map<MatXX> Vout(out.V.data());
  Vout = 0.5 * (V + V.transpose());
  Vout.diagonal().array() += in.mu;
  return true;
}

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
  if (nu == 7) {
    switch (ndx) {
      case 14: return &riccati_step_fixed_impl<14, 7>;
      case 15: return &riccati_step_fixed_impl<15, 7>;
      case 17: return &riccati_step_fixed_impl<17, 7>;
      case 21: return &riccati_step_fixed_impl<21, 7>;
      default: break;
    }
  }
  return nullptr;
}

RiccatiStep select_riccati_step(int ndx, int nu) {
  const RiccatiStep fixed = riccati_step_fixed(ndx, nu);
  return fixed != nullptr ? fixed : &riccati_step_dynamic;
}

}  // namespace ffmpc::solver
