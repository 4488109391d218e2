#include "ffmpc/ocp/action.hpp"

#include <array>
#include <cassert>
#include <span>

namespace ffmpc::ocp {

Action::Action(std::shared_ptr<const Dynamics> dynamics, bool terminal)
    : dynamics_(std::move(dynamics)), terminal_(terminal) {
  assert(dynamics_ != nullptr);
}

Result<Cost*> Action::add_cost(std::string name, std::unique_ptr<Cost> cost) {
  assert(cost != nullptr);
  if (find_cost(name) != nullptr) {
    return fail(ErrorKind::config, "the cost term '" + name + "' is given twice");
  }
  if (Status ok = cost->check(dynamics_->signal_layout()); !ok) {
    return std::unexpected(std::move(ok.error()).note("in the cost term '" + name + "'"));
  }
  costs_.push_back({std::move(name), std::move(cost)});
  return costs_.back().cost.get();
}

Status Action::set_constraints(NodeConstraints constraints) {
  if (Status ok = constraints.check(dynamics_->signal_layout()); !ok) return ok;
  constraints_ = std::move(constraints);
  return {};
}

Cost* Action::find_cost(std::string_view name) {
  for (NamedCost& c : costs_) {
    if (c.name == name) return c.cost.get();
  }
  return nullptr;
}

const Cost* Action::find_cost(std::string_view name) const {
  for (const NamedCost& c : costs_) {
    if (c.name == name) return c.cost.get();
  }
  return nullptr;
}

std::unique_ptr<ActionData> Action::make_data() const {
  auto data = std::make_unique<ActionData>();
  data->dynamics = dynamics_->make_data();
  const SignalLayout& layout = dynamics_->signal_layout();
  data->costs.reserve(costs_.size());
  for (const NamedCost& c : costs_) data->costs.push_back(c.cost->make_data(layout));
  data->Lz = Eigen::VectorXd::Zero(layout.nz());
  data->Lzz = Eigen::MatrixXd::Zero(layout.nz(), layout.nz());
  data->u_terminal = Eigen::VectorXd::Zero(dynamics_->nu());
  data->x_calc = Eigen::VectorXd::Zero(dynamics_->nx());
  data->u_calc = Eigen::VectorXd::Zero(dynamics_->nu());
  data->dynamics_point.x = data->x_calc;
  data->dynamics_point.u = data->u_calc;
  return data;
}

void Action::calc(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& u) const {
  assert(data.costs.size() == costs_.size() && "make_data after the last add_cost");
  assert(x.size() == data.x_calc.size());
  data.x_calc = x;
  if (terminal_) {
    data.u_calc = data.u_terminal;
  } else {
    assert(u.size() == nu());
    data.u_calc = u;
  }
  ActionData::DynamicsPoint& at = data.dynamics_point;
  if (!at.calc || at.contact != contact_ || at.x != data.x_calc || at.u != data.u_calc) {
    dynamics_->calc(*data.dynamics, contact_, data.x_calc, data.u_calc);
    at.x = data.x_calc;
    at.u = data.u_calc;
    at.contact = contact_;
    at.calc = true;
    at.diff = false;
  }
  data.calc_done = true;
  const Signals& signals = data.dynamics->signals;
  double total = 0.0;
  for (std::size_t i = 0; i < costs_.size(); ++i) {
    const Cost& cost = *costs_[i].cost;
    if (!cost.active()) continue;
    cost.calc(*data.costs[i], signals);
    total += cost.value(*data.costs[i]);
  }
  data.cost = cost_scale() * total;
}

namespace {

using ColumnSpan = CostData::ColumnSpan;

// o[0, n) += sum_k S_k[0, n) a[k], S_k = S + k * lds: one column of a product Aᵀ (W² A) on a
// pair of column spans. NR > 0 fixes the residual size at compile time (the k-sum unrolled, one
// pass over o); NR = 0 is the general size nr.
template <int NR>
void add_column(const double* __restrict S, Eigen::Index lds, Eigen::Index nr,
                const double* __restrict a, double* __restrict o, Eigen::Index n) {
  if constexpr (NR > 0) {
    std::array<double, NR> ak;
    for (int k = 0; k < NR; ++k) ak[static_cast<std::size_t>(k)] = a[k];
    for (Eigen::Index i = 0; i < n; ++i) {
      double sum = o[i];
      for (int k = 0; k < NR; ++k) sum += S[k * lds + i] * ak[static_cast<std::size_t>(k)];
      o[i] = sum;
    }
  } else {
    for (Eigen::Index k = 0; k < nr; ++k) {
      const double* sk = S + k * lds;
      const double ak = a[k];
      for (Eigen::Index i = 0; i < n; ++i) o[i] += sk[i] * ak;
    }
  }
}

// The Gauss-Newton terms of one residual block R (nr x nz, column-major) whose nonzero columns
// (besides an identity block) lie in `spans`: Lzz += Rᵀ diag(w2) R and Lz += Rᵀ wr over the
// spans, every block in full (both triangles: no mirror), with S (nr x nz storage, row k at k *
// nz) left holding diag(w2) R on the spans' columns. Written out: at these sizes (nr <= 7, nz <=
// 3 nv) Eigen's GEMM path spends more in packing than in the product; here each column of a
// block is one pass of nr fused multiply-adds, which the compiler vectorises.
template <int NR>
void add_gauss_newton(const Eigen::MatrixXd& R, std::span<const ColumnSpan> spans, const double* w2,
                      const double* wr, double* S, Eigen::MatrixXd& Lzz, Eigen::VectorXd& Lz) {
  const Eigen::Index nr = NR > 0 ? NR : R.rows();
  const Eigen::Index nz = R.cols();
  assert(NR == 0 || NR == R.rows());
  for (const ColumnSpan& span : spans) {
    for (Eigen::Index j = span.begin; j < span.end; ++j) {
      const double* a = R.data() + j * nr;
      double gj = 0.0;
      for (Eigen::Index k = 0; k < nr; ++k) {
        S[k * nz + j] = w2[k] * a[k];
        gj += a[k] * wr[k];
      }
      Lz[j] += gj;
    }
  }
  for (const ColumnSpan& cols : spans) {
    for (Eigen::Index j = cols.begin; j < cols.end; ++j) {
      const double* a = R.data() + j * nr;
      double* o = Lzz.data() + j * Lzz.rows();
      for (const ColumnSpan& rows : spans) {
        add_column<NR>(S + rows.begin, nz, nr, a, o + rows.begin, rows.end - rows.begin);
      }
    }
  }
}

using GaussNewtonKernel = void (*)(const Eigen::MatrixXd&, std::span<const ColumnSpan>,
                                   const double*, const double*, double*, Eigen::MatrixXd&,
                                   Eigen::VectorXd&);

// The kernel for a residual of size nr: unrolled for the common sizes (a force or a rate, a
// translation, a twist or a 6-DoF joint vector, the iiwa's 7 joints).
GaussNewtonKernel gauss_newton_kernel(Eigen::Index nr) {
  switch (nr) {
    case 1: return &add_gauss_newton<1>;
    case 3: return &add_gauss_newton<3>;
    case 6: return &add_gauss_newton<6>;
    case 7: return &add_gauss_newton<7>;
    default: return &add_gauss_newton<0>;
  }
}

}  // namespace

void Action::calc_diff(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& u) const {
  // The contract (action.hpp): the dynamics and the costs reuse calc's results at this point.
  // (calc_done: the dynamics data are at calc's point too.)
  const bool same_point = data.calc_done && data.x_calc == x && (terminal_ || data.u_calc == u) &&
                          data.dynamics_point.contact == contact_;
  if (!same_point) calc(data, x, u);
  ActionData::DynamicsPoint& at = data.dynamics_point;
  if (terminal_) {
    DerivativeNeeds needs;
    for (const NamedCost& c : costs_) {
      if (c.cost->active()) needs |= c.cost->derivative_needs();
    }
    if (!at.diff || (DerivativeNeeds(at.needs) |= needs) != at.needs) {
      dynamics_->calc_diff_terminal(*data.dynamics, contact_, x, data.u_terminal, needs);
      at.diff = true;
      at.needs = needs;
    }
  } else if (!at.diff || at.needs != DerivativeNeeds::all()) {
    dynamics_->calc_diff(*data.dynamics, contact_, x, u);
    at.diff = true;
    at.needs = DerivativeNeeds::all();
  }
  const Signals& signals = data.dynamics->signals;
  data.Lz.setZero();
  data.Lzz.setZero();
  for (std::size_t i = 0; i < costs_.size(); ++i) {
    const Cost& cost = *costs_[i].cost;
    if (!cost.active()) continue;
    CostData& d = *data.costs[i];
    cost.calc_diff(d, signals);
    // Gauss-Newton: gradient c R^T W^2 r, Hessian c R^T W^2 R, on the nonzero columns of R only.
    const double c = cost_scale() * cost.weight();
    const int nr = cost.nr();
    d.scaled_w2 = c * cost.axes_weights().array().square();
    d.weighted_r = d.scaled_w2.cwiseProduct(d.r);
    const std::array<ColumnSpan, 1> whole{ColumnSpan{d.col_begin, d.col_end}};
    const std::span<const ColumnSpan> spans =
        d.columns_declared() ? d.dense_spans() : std::span<const ColumnSpan>(whole);
    double* S = d.weighted_R.data();
    gauss_newton_kernel(nr)(d.R, spans, d.scaled_w2.data(), d.weighted_r.data(), S, data.Lzz,
                            data.Lz);
    const int ci = d.identity_col();
    if (ci < 0) continue;
    // R = [A on the dense spans] + [I on ci..ci + nr): Rᵀ W² R adds the diagonal W² and the cross
    // blocks W² A (rows ci..) and its transpose.
    const Eigen::Index nz = d.R.cols();
    data.Lz.segment(ci, nr) += d.weighted_r;
    data.Lzz.diagonal().segment(ci, nr) += d.scaled_w2;
    for (int k = 0; k < nr; ++k) {
      const double* s = S + k * nz;
      double* col = data.Lzz.data() + (ci + k) * data.Lzz.rows();  // Lzz(.., ci + k)
      for (const ColumnSpan& span : spans) {
        assert(span.end <= ci || ci + nr <= span.begin);
        for (int j = span.begin; j < span.end; ++j) {
          col[j] += s[j];
          data.Lzz(ci + k, j) += s[j];
        }
      }
    }
  }
}

std::unique_ptr<Action> Action::clone(bool terminal) const {
  auto copy = std::make_unique<Action>(dynamics_, terminal);
  for (const NamedCost& c : costs_) copy->costs_.push_back({c.name, c.cost->clone()});
  copy->contact_ = contact_;
  copy->constraints_ = constraints_;
  return copy;
}

}  // namespace ffmpc::ocp
