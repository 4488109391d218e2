#include "ffmpc/solver/csqp.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace ffmpc::solver {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Projection of (a, b, t) onto the cone mu t >= |(a, b)|: identity inside, the apex inside the
// polar cone (mu |(a, b)| <= -t), else the nearest point of the boundary ray in (a, b)'s plane.
void project_cone(double mu, double& a, double& b, double& t) {
  const double r = std::hypot(a, b);
  if (r <= mu * t) return;
  if (mu * r <= -t) {
    a = b = t = 0.0;
    return;
  }
  const double tp = (mu * r + t) / (1.0 + mu * mu);
  const double s = mu * tp / r;
  a *= s;
  b *= s;
  t = tp;
}

}  // namespace

ConstrainedBackwardPass::ConstrainedBackwardPass(const SqpIterate& it, const CsqpOptions& qp)
    : riccati_(it), ndx_(it.ndx) {
  const ocp::Problem& problem = it.problem;
  const int N = it.N;
  set_qp_options(qp);
  rows_.resize(static_cast<std::size_t>(N) + 1);
  int widest = 0;
  const int nz = it.ndx + it.nu;
  for (int k = 0; k <= N; ++k) {
    const ocp::Action& action = k < N ? problem.running(k) : problem.terminal();
    const ocp::NodeConstraints& constraints = action.constraints();
    const ocp::SignalLayout& layout = action.dynamics().signal_layout();
    Rows& r = rows_[static_cast<std::size_t>(k)];
    std::vector<double> lower, upper;
    // x_0 is the measured state, the terminal node has no control.
    const auto usable = [&](int index) {
      return (k > 0 || index >= ndx_) && (k < N || index < ndx_);
    };
    for (const ocp::SignalBound& b : constraints.bounds) {
      const ocp::SignalShape& shape = layout[b.signal];
      for (int i = 0; i < shape.dim; ++i) {
        const int index = shape.offset + i;
        if (!usable(index) || (b.lower[i] == -kInf && b.upper[i] == kInf)) continue;
        r.index.push_back(index);
        lower.push_back(b.lower[i]);
        upper.push_back(b.upper[i]);
      }
    }
    if (constraints.friction_cone && k > 0) {
      const ocp::SignalShape& shape = layout[ocp::Signal::lambda];
      r.cone = static_cast<int>(r.index.size());
      r.mu = constraints.friction_cone->mu;
      for (int axis = 0; axis < 3; ++axis) {
        const auto& axes = layout.contact.axes;
        const auto i = std::find(axes.begin(), axes.begin() + 3, axis) - axes.begin();
        r.index.push_back(shape.offset + static_cast<int>(i));
        lower.push_back(-kInf);
        upper.push_back(kInf);
      }
    }
    const auto m = static_cast<Eigen::Index>(r.index.size());
    r.lower = Eigen::Map<const Eigen::VectorXd>(lower.data(), m);
    r.upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), m);
    for (Eigen::VectorXd* v :
         {&r.c, &r.ct, &r.ct_new, &r.chat, &r.z, &r.y, &r.tmp, &r.rho, &r.penalised}) {
      *v = Eigen::VectorXd::Zero(m);
    }
    r.Lz_saved = Eigen::VectorXd::Zero(nz);
    r.diag_saved = Eigen::VectorXd::Zero(nz);
    r.residual = Eigen::VectorXd::Zero(nz);
    rows_total_ += static_cast<int>(m);
    widest = std::max(widest, static_cast<int>(m));
  }
  values_ = Eigen::VectorXd::Zero(widest);
}

void ConstrainedBackwardPass::set_qp_options(const CsqpOptions& qp) {
  assert(qp.qp_max_iterations >= 1 && qp.qp_tolerance_abs >= 0.0 && qp.qp_tolerance_rel >= 0.0);
  assert(qp.rho > 0.0);
  qp_ = qp;
}

void ConstrainedBackwardPass::project_rows(const Rows& rows, Eigen::Ref<Eigen::VectorXd> v) const {
  const Eigen::Index boxes = rows.cone >= 0 ? rows.cone : v.size();
  for (Eigen::Index i = 0; i < boxes; ++i) v[i] = std::clamp(v[i], rows.lower[i], rows.upper[i]);
  if (rows.cone >= 0) project_cone(rows.mu, v[rows.cone], v[rows.cone + 1], v[rows.cone + 2]);
}

double ConstrainedBackwardPass::row_violation(const Rows& rows, const Eigen::VectorXd& v) const {
  double worst = 0.0;
  const Eigen::Index boxes = rows.cone >= 0 ? rows.cone : v.size();
  for (Eigen::Index i = 0; i < boxes; ++i) {
    worst = std::max({worst, v[i] - rows.upper[i], rows.lower[i] - v[i]});
  }
  if (rows.cone >= 0) {
    const double r = std::hypot(v[rows.cone], v[rows.cone + 1]);
    worst = std::max(worst, r - rows.mu * v[rows.cone + 2]);
  }
  return worst;
}

void ConstrainedBackwardPass::project(std::vector<Eigen::VectorXd>& xs,
                                      std::vector<Eigen::VectorXd>& us) const {
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Rows& r = rows_[k];
    const auto at = [&](int index) -> double& {
      return index < ndx_ ? xs[k][index] : us[k][index - ndx_];
    };
    // The cone first: clipping a lower force bound afterwards only moves deeper into the cone.
    if (r.cone >= 0) {
      project_cone(r.mu, at(r.index[static_cast<std::size_t>(r.cone)]),
                   at(r.index[static_cast<std::size_t>(r.cone) + 1]),
                   at(r.index[static_cast<std::size_t>(r.cone) + 2]));
    }
    const std::size_t boxes = r.cone >= 0 ? static_cast<std::size_t>(r.cone) : r.index.size();
    for (std::size_t i = 0; i < boxes; ++i) {
      double& v = at(r.index[i]);
      v = std::clamp(v, r.lower[static_cast<Eigen::Index>(i)],
                     r.upper[static_cast<Eigen::Index>(i)]);
    }
  }
}

double ConstrainedBackwardPass::constraint_violation(const std::vector<Eigen::VectorXd>& xs,
                                                     const std::vector<Eigen::VectorXd>& us) const {
  double worst = 0.0;
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Rows& r = rows_[k];
    auto v = values_.head(static_cast<Eigen::Index>(r.index.size()));
    for (std::size_t i = 0; i < r.index.size(); ++i) {
      const int index = r.index[i];
      v[static_cast<Eigen::Index>(i)] = index < ndx_ ? xs[k][index] : us[k][index - ndx_];
    }
    worst = std::max(worst, row_violation(r, values_.head(v.size())));
  }
  return worst;
}

void ConstrainedBackwardPass::gather(const SqpIterate& it, bool with_step) {
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    Rows& r = rows_[k];
    for (std::size_t i = 0; i < r.index.size(); ++i) {
      const int index = r.index[i];
      const auto j = static_cast<Eigen::Index>(i);
      r.c[j] = index < ndx_ ? it.plan.xs[k][index] : it.plan.us[k][index - ndx_];
      if (with_step) r.ct[j] = r.c[j] + (index < ndx_ ? it.dx[k][index] : it.du[k][index - ndx_]);
    }
  }
}

void ConstrainedBackwardPass::save_model(const SqpIterate& it) {
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    Rows& r = rows_[k];
    if (r.index.empty()) continue;
    const ocp::ActionData& d = *it.data[k];
    r.Lz_saved = d.Lz;
    r.diag_saved = d.Lzz.diagonal();
  }
}

void ConstrainedBackwardPass::restore_model(SqpIterate& it) {
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Rows& r = rows_[k];
    if (r.index.empty()) continue;
    ocp::ActionData& d = *it.data[k];
    d.Lz = r.Lz_saved;
    d.Lzz.diagonal() = r.diag_saved;
  }
}

void ConstrainedBackwardPass::augment(SqpIterate& it) {
  // The augmented Lagrangian's quadratic model on the rows the projection moved (the active
  // ones), rho/2 |c + S dz + y/rho - z|^2_P with P = I on a box row and on a cone at its apex, and
  // P = n n^T (n the cone's normal at z) on a cone projected onto its surface (its tangential
  // directions are free); the other rows are free.
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    Rows& r = rows_[k];
    ocp::ActionData& d = *it.data[k];
    const Eigen::Index boxes = r.cone >= 0 ? r.cone : r.c.size();
    for (Eigen::Index j = 0; j < boxes; ++j) {
      const int index = r.index[static_cast<std::size_t>(j)];
      const bool active = r.z[j] != r.ct[j] + r.y[j] / r.rho[j];
      r.penalised[j] = active ? 1.0 : 0.0;
      if (!active) continue;
      d.Lzz(index, index) += r.rho[j];
      d.Lz[index] += r.y[j] - r.rho[j] * (r.z[j] - r.c[j]);
    }
    if (r.cone < 0) continue;
    const auto rows = Eigen::seqN(r.cone, 3);
    const double rho = r.rho[r.cone];
    const Eigen::Vector3d p = r.ct(rows) + r.y(rows) / rho;
    const Eigen::Vector3d gap = p - r.z(rows);
    const std::array<int, 3> idx = {r.index[static_cast<std::size_t>(r.cone)],
                                    r.index[static_cast<std::size_t>(r.cone) + 1],
                                    r.index[static_cast<std::size_t>(r.cone) + 2]};
    r.penalised(rows).setZero();
    if (gap.squaredNorm() == 0.0) continue;
    // Constant part of the model's gradient: P (c + y/rho - z).
    const Eigen::Vector3d offset = r.c(rows) + r.y(rows) / rho - r.z(rows);
    if (r.z(rows).squaredNorm() == 0.0) {
      r.penalised(rows).setOnes();
      for (int a = 0; a < 3; ++a) {
        d.Lzz(idx[a], idx[a]) += rho;
        d.Lz[idx[a]] += rho * offset[a];
      }
    } else {
      r.penalised(rows).setConstant(2.0);
      r.normal = gap.normalized();
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) d.Lzz(idx[a], idx[b]) += rho * r.normal[a] * r.normal[b];
        d.Lz[idx[a]] += rho * r.normal[a] * r.normal.dot(offset);
      }
    }
  }
}

bool ConstrainedBackwardPass::compute_step(SqpIterate& it) {
  if (rows_total_ == 0) return riccati_.compute_step(it);
  // The unconstrained step: when it is feasible it solves the QP, with y = 0.
  if (!riccati_.compute_step(it)) return false;
  ++it.report.qp_iterations;
  gather(it, true);
  double violation = 0.0;
  for (const Rows& r : rows_) violation = std::max(violation, row_violation(r, r.ct));
  if (violation <= qp_.qp_tolerance_abs) {
    for (Rows& r : rows_) {
      r.y.setZero();
      r.z = r.ct;
    }
    return true;
  }
  save_model(it);
  for (Rows& r : rows_) {
    r.rho.setConstant(qp_.rho);
    r.tmp = r.ct + r.y.cwiseQuotient(r.rho);
    r.z = r.tmp;
    project_rows(r, r.z);
  }
  for (int j = 1; j <= qp_.qp_max_iterations; ++j) {
    augment(it);
    const bool ok = riccati_.compute_step(it);
    restore_model(it);
    if (!ok) return false;
    ++it.report.qp_iterations;
    double primal = 0.0, dual = 0.0, scale_c = 0.0, scale_y = 0.0, scale_g = 0.0;
    for (std::size_t k = 0; k < rows_.size(); ++k) {
      Rows& r = rows_[k];
      if (r.index.empty()) continue;
      for (std::size_t i = 0; i < r.index.size(); ++i) {
        const int index = r.index[i];
        const auto q = static_cast<Eigen::Index>(i);
        r.ct_new[q] = r.c[q] + (index < ndx_ ? it.dx[k][index] : it.du[k][index - ndx_]);
        r.tmp[q] = r.ct_new[q] + r.y[q] / r.rho[q];
      }
      r.chat = r.tmp;  // c~ + y / rho before the projection
      project_rows(r, r.tmp);
      // The QP's stationarity at (dz~, the Riccati multipliers, y+): the model's gradient
      // rho P (c~+ + y/rho - z) on the penalised rows, minus y+.
      for (const int index : r.index) r.residual[index] = 0.0;
      for (std::size_t i = 0; i < r.index.size(); ++i) {
        const auto q = static_cast<Eigen::Index>(i);
        if (r.penalised[q] == 1.0) r.residual[r.index[i]] += r.rho[q] * (r.chat[q] - r.z[q]);
      }
      if (r.cone >= 0 && r.penalised[r.cone] == 2.0) {
        const auto rows = Eigen::seqN(r.cone, 3);
        const double along = r.normal.dot(r.chat(rows) - r.z(rows));
        for (int a = 0; a < 3; ++a) {
          r.residual[r.index[static_cast<std::size_t>(r.cone + a)]] +=
              r.rho[r.cone] * r.normal[a] * along;
        }
      }
      for (std::size_t i = 0; i < r.index.size(); ++i) {
        const int index = r.index[i];
        const auto q = static_cast<Eigen::Index>(i);
        const double y_new = r.rho[q] * (r.chat[q] - r.tmp[q]);
        r.residual[index] -= y_new;
        r.y[q] = y_new;
        primal = std::max(primal, std::abs(r.ct_new[q] - r.tmp[q]));
        scale_c = std::max({scale_c, std::abs(r.ct_new[q]), std::abs(r.tmp[q])});
        scale_y = std::max(scale_y, std::abs(r.y[q]));
        scale_g = std::max(scale_g, std::abs(r.Lz_saved[index]));
      }
      for (const int index : r.index) dual = std::max(dual, std::abs(r.residual[index]));
      r.ct.swap(r.ct_new);
      r.z.swap(r.tmp);
    }
    const double eps_primal = qp_.qp_tolerance_abs + qp_.qp_tolerance_rel * scale_c;
    const double eps_dual =
        qp_.qp_tolerance_abs + qp_.qp_tolerance_rel * std::max(scale_y, scale_g);
    if (primal <= eps_primal && dual <= eps_dual) break;
  }
  return true;
}

double ConstrainedBackwardPass::kkt(SqpIterate& it) {
  if (rows_total_ == 0) return riccati_.kkt(it);
  // Stationarity with the bound multipliers: L_z + S^T y in place of L_z, restored exactly.
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    Rows& r = rows_[k];
    ocp::ActionData& d = *it.data[k];
    for (std::size_t i = 0; i < r.index.size(); ++i) {
      const auto q = static_cast<Eigen::Index>(i);
      r.tmp[q] = d.Lz[r.index[i]];
      d.Lz[r.index[i]] += r.y[q];
    }
  }
  double worst = riccati_.kkt(it);
  for (std::size_t k = rows_.size(); k-- > 0;) {
    Rows& r = rows_[k];
    ocp::ActionData& d = *it.data[k];
    for (std::size_t i = r.index.size(); i-- > 0;) {
      d.Lz[r.index[i]] = r.tmp[static_cast<Eigen::Index>(i)];
    }
  }
  // Feasibility and complementarity of the iterate (c = S w, gathered by compute_step).
  for (const Rows& r : rows_) {
    worst = std::max(worst, row_violation(r, r.c));
    const Eigen::Index boxes = r.cone >= 0 ? r.cone : r.c.size();
    for (Eigen::Index i = 0; i < boxes; ++i) {
      if (r.y[i] > 0.0) worst = std::max(worst, std::min(r.y[i], r.upper[i] - r.c[i]));
      if (r.y[i] < 0.0) worst = std::max(worst, std::min(-r.y[i], r.c[i] - r.lower[i]));
    }
    if (r.cone >= 0)
      worst = std::max(worst, std::abs(r.y.segment(r.cone, 3).dot(r.c.segment(r.cone, 3))));
  }
  return worst;
}

CsqpSolver::CsqpSolver(ocp::Problem& problem, SqpOptions options, CsqpOptions qp)
    : it_(problem, options), step_(it_, qp), search_(options) {
  set_options(options);
}

const SolveReport& CsqpSolver::solve(double start_time) {
  return run_sqp(it_, step_, search_, start_time);
}

void CsqpSolver::set_options(const SqpOptions& options) {
  assert(options.max_iterations >= 0 && options.filter_size >= 1 && options.line_search_steps >= 1);
  it_.options = options;
  it_.set_max_iterations(options.max_iterations);
  search_.set_options(options);
}

}  // namespace ffmpc::solver
