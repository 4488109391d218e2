#include "ffmpc_test/dense_qp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ffmpc::test {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The equality-constrained QP with the bounds of `active` (-1 lower, +1 upper) as equalities.
DenseQpSolution solve_on_active_set(const DenseQp& qp, const std::vector<int>& active) {
  const auto n = qp.H.rows();
  const auto m = qp.C.rows();
  std::vector<Eigen::Index> rows;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (active[static_cast<std::size_t>(i)] != 0) rows.push_back(i);
  }
  const auto a = static_cast<Eigen::Index>(rows.size());
  MatrixXd K = MatrixXd::Zero(n + m + a, n + m + a);
  VectorXd rhs = VectorXd::Zero(n + m + a);
  K.topLeftCorner(n, n) = qp.H;
  K.block(0, n, n, m) = qp.C.transpose();
  K.block(n, 0, m, n) = qp.C;
  rhs.head(n) = -qp.g;
  rhs.segment(n, m) = qp.d;
  for (Eigen::Index j = 0; j < a; ++j) {
    const Eigen::Index i = rows[static_cast<std::size_t>(j)];
    K(n + m + j, i) = 1.0;
    K(i, n + m + j) = 1.0;
    rhs[n + m + j] = active[static_cast<std::size_t>(i)] > 0 ? qp.upper[i] : qp.lower[i];
  }
  const VectorXd sol = K.fullPivLu().solve(rhs);
  DenseQpSolution out;
  out.z = sol.head(n);
  out.y = VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < a; ++j) out.y[rows[static_cast<std::size_t>(j)]] = sol[n + m + j];
  out.active = static_cast<int>(a);
  return out;
}

}  // namespace

DenseQpSolution solve_dense_qp(const DenseQp& qp) {
  const auto n = qp.H.rows();
  const auto m = qp.C.rows();
  const VectorXd has_l = qp.lower.array().isFinite().cast<double>();
  const VectorXd has_u = qp.upper.array().isFinite().cast<double>();
  const VectorXd lower = qp.lower.array().isFinite().select(qp.lower, 0.0);
  const VectorXd upper = qp.upper.array().isFinite().select(qp.upper, 0.0);
  // Start strictly inside the bounds.
  VectorXd z = VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (has_l[i] > 0 && has_u[i] > 0) {
      z[i] = 0.5 * (lower[i] + upper[i]);
    } else if (has_l[i] > 0) {
      z[i] = lower[i] + 1.0;
    } else if (has_u[i] > 0) {
      z[i] = upper[i] - 1.0;
    }
  }
  VectorXd nu = VectorXd::Zero(m);
  VectorXd wl = has_l, wu = has_u;  // bound duals (1 where a bound exists)
  const double count = std::max(1.0, has_l.sum() + has_u.sum());
  MatrixXd K = MatrixXd::Zero(n + m, n + m);
  VectorXd rhs(n + m);
  bool converged = false;
  for (int iter = 0; iter < 200; ++iter) {
    const VectorXd sl = (z - lower).cwiseProduct(has_l) + (VectorXd::Ones(n) - has_l);
    const VectorXd su = (upper - z).cwiseProduct(has_u) + (VectorXd::Ones(n) - has_u);
    const VectorXd rd = qp.H * z + qp.g + qp.C.transpose() * nu - wl + wu;
    const VectorXd rp = qp.C * z - qp.d;
    const double mu = (sl.cwiseProduct(wl).dot(has_l) + su.cwiseProduct(wu).dot(has_u)) / count;
    const double scale = std::max({1.0, qp.g.lpNorm<Eigen::Infinity>(),
                                   qp.d.lpNorm<Eigen::Infinity>(), nu.lpNorm<Eigen::Infinity>()});
    if (std::max({rd.lpNorm<Eigen::Infinity>(), rp.lpNorm<Eigen::Infinity>(), mu}) <
        1e-10 * scale) {
      converged = true;
      break;
    }
    const double target = 0.1 * mu;
    const VectorXd D =
        wl.cwiseQuotient(sl).cwiseProduct(has_l) + wu.cwiseQuotient(su).cwiseProduct(has_u);
    K.setZero();
    K.topLeftCorner(n, n) = qp.H;
    K.topLeftCorner(n, n).diagonal() += D;
    K.topRightCorner(n, m) = qp.C.transpose();
    K.bottomLeftCorner(m, n) = qp.C;
    const VectorXd el = (VectorXd::Constant(n, target).cwiseQuotient(sl) - wl).cwiseProduct(has_l);
    const VectorXd eu = (VectorXd::Constant(n, target).cwiseQuotient(su) - wu).cwiseProduct(has_u);
    rhs.head(n) = -rd + el - eu;
    rhs.tail(m) = -rp;
    const VectorXd step = K.fullPivLu().solve(rhs);
    const VectorXd dz = step.head(n);
    const VectorXd dnu = step.tail(m);
    const VectorXd dwl = (VectorXd::Constant(n, target) - sl.cwiseProduct(wl) - wl.cwiseProduct(dz))
                             .cwiseQuotient(sl)
                             .cwiseProduct(has_l);
    const VectorXd dwu = (VectorXd::Constant(n, target) - su.cwiseProduct(wu) + wu.cwiseProduct(dz))
                             .cwiseQuotient(su)
                             .cwiseProduct(has_u);
    // Fraction to the boundary for the slacks and the duals.
    double alpha = 1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (has_l[i] > 0) {
        if (dz[i] < 0) alpha = std::min(alpha, -0.995 * sl[i] / dz[i]);
        if (dwl[i] < 0) alpha = std::min(alpha, -0.995 * wl[i] / dwl[i]);
      }
      if (has_u[i] > 0) {
        if (dz[i] > 0) alpha = std::min(alpha, 0.995 * su[i] / dz[i]);
        if (dwu[i] < 0) alpha = std::min(alpha, -0.995 * wu[i] / dwu[i]);
      }
    }
    z += alpha * dz;
    nu += alpha * dnu;
    wl += alpha * dwl;
    wu += alpha * dwu;
  }
  // The interior point stops at mu = 1e-10 (relative; beyond, its system is too ill-conditioned);
  // the active set it found (strict complementarity: dual above slack) is then solved exactly.
  std::vector<int> active(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (has_l[i] > 0 && wl[i] > z[i] - lower[i]) active[static_cast<std::size_t>(i)] = -1;
    if (has_u[i] > 0 && wu[i] > upper[i] - z[i]) active[static_cast<std::size_t>(i)] = 1;
  }
  // A few active-set corrections for rows the interior point left ambiguous (weakly active):
  // drop a wrong-signed multiplier, add a violated bound.
  DenseQpSolution out;
  bool kkt = false;
  for (int pass = 0; pass < 20 && !kkt; ++pass) {
    out = solve_on_active_set(qp, active);
    kkt = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      auto& side = active[static_cast<std::size_t>(i)];
      if (side != 0 && side * out.y[i] < -1e-12) {
        side = 0;
        kkt = false;
      } else if (side == 0 && out.z[i] > qp.upper[i] + 1e-12) {
        side = 1;
        kkt = false;
      } else if (side == 0 && out.z[i] < qp.lower[i] - 1e-12) {
        side = -1;
        kkt = false;
      }
    }
  }
  kkt = kkt && converged;
  out.converged = kkt;
  return out;
}

DenseQp make_dense_qp(ocp::Problem& problem, const std::vector<Eigen::VectorXd>& xs,
                      const std::vector<Eigen::VectorXd>& us) {
  const int N = problem.horizon();
  const int nx = problem.ndx();
  const int nu = problem.nu();
  const int nz = (N + 1) * nx + N * nu;
  const double inf = std::numeric_limits<double>::infinity();
  DenseQp qp;
  qp.H = MatrixXd::Zero(nz, nz);
  qp.g = VectorXd::Zero(nz);
  qp.C = MatrixXd::Zero((N + 1) * nx, nz);
  qp.d = VectorXd::Zero((N + 1) * nx);
  qp.lower = VectorXd::Constant(nz, -inf);
  qp.upper = VectorXd::Constant(nz, inf);
  qp.C.block(0, 0, nx, nx).setIdentity();
  qp.d.head(nx) = problem.x0() - xs[0];
  for (int k = 0; k <= N; ++k) {
    const bool terminal = k == N;
    ocp::Action& a = terminal ? problem.terminal() : problem.running(k);
    auto data = a.make_data();
    const auto i = static_cast<std::size_t>(k);
    const Eigen::VectorXd u = terminal ? data->u_terminal : us[i];
    a.calc(*data, xs[i], u);
    a.calc_diff(*data, xs[i], u);
    const int xo = dense_x_offset(problem, k);
    if (terminal) {
      qp.H.block(xo, xo, nx, nx) = data->Lzz.topLeftCorner(nx, nx);
      qp.g.segment(xo, nx) = data->Lz.head(nx);
    } else {
      qp.H.block(xo, xo, nx + nu, nx + nu) = data->Lzz;
      qp.g.segment(xo, nx + nu) = data->Lz;
      const int row = (k + 1) * nx;
      qp.C.block(row, dense_x_offset(problem, k + 1), nx, nx).setIdentity();
      qp.C.block(row, xo, nx, nx) = -data->Fx();
      qp.C.block(row, xo + nx, nx, nu) = -data->Fu();
      qp.d.segment(row, nx) = data->xnext() - xs[i + 1];
    }
    const ocp::SignalLayout& layout = a.dynamics().signal_layout();
    for (const ocp::SignalBound& b : a.constraints().bounds) {
      const ocp::SignalShape& s = layout[b.signal];
      for (int j = 0; j < s.dim; ++j) {
        const int index = s.offset + j;
        if ((k == 0 && index < nx) || (terminal && index >= nx)) continue;
        const double w = index < nx ? xs[i][index] : us[i][index - nx];
        qp.lower[xo + index] = std::max(qp.lower[xo + index], b.lower[j] - w);
        qp.upper[xo + index] = std::min(qp.upper[xo + index], b.upper[j] - w);
      }
    }
  }
  return qp;
}

}  // namespace ffmpc::test
