#include "ffmpc/ocp/action.hpp"

#include <cassert>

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
  return data;
}

void Action::calc(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& u) const {
  assert(data.costs.size() == costs_.size() && "make_data after the last add_cost");
  assert(x.size() == data.x_calc.size());
  data.x_calc = x;
  if (terminal_) {
    data.u_calc = data.u_terminal;
    dynamics_->calc(*data.dynamics, contact_, x, data.u_terminal);
  } else {
    assert(u.size() == nu());
    data.u_calc = u;
    dynamics_->calc(*data.dynamics, contact_, x, u);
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

// The Gauss-Newton terms of one residual block A (nr x n, column-major, leading dimension lda):
// out (n x n, leading dimension ldo; its lower triangle) += Aᵀ diag(w2) A and g (n) += Aᵀ wr, with
// S (n x nr, packed) left holding diag(w2) A transposed. Written out: at these sizes (nr <= 7, n <=
// 3 nv) Eigen's GEMM path spends more in packing than in the product; here each column of out is a
// sum of nr contiguous axpys, which the compiler vectorises.
void add_gauss_newton(const double* A, Eigen::Index lda, Eigen::Index nr, Eigen::Index n,
                      const double* w2, const double* wr, double* S, double* out, Eigen::Index ldo,
                      double* g) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const double* a = A + i * lda;
    double gi = 0.0;
    for (Eigen::Index k = 0; k < nr; ++k) {
      S[k * n + i] = w2[k] * a[k];
      gi += a[k] * wr[k];
    }
    g[i] += gi;
  }
  // The lower triangle only (out is a diagonal block of the symmetric Lzz, mirrored at the end).
  for (Eigen::Index j = 0; j < n; ++j) {
    double* o = out + j * ldo;
    const double* a = A + j * lda;
    for (Eigen::Index k = 0; k < nr; ++k) {
      const double akj = a[k];
      const double* s = S + k * n;
      for (Eigen::Index i = j; i < n; ++i) o[i] += s[i] * akj;
    }
  }
}

}  // namespace

void Action::calc_diff(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& u) const {
  // The contract (action.hpp): the dynamics and the costs reuse calc's results at this point.
  const bool same_point = data.calc_done && data.x_calc == x && (terminal_ || data.u_calc == u);
  if (!same_point) calc(data, x, u);
  if (terminal_) {
    dynamics_->calc_diff(*data.dynamics, contact_, x, data.u_terminal);
  } else {
    dynamics_->calc_diff(*data.dynamics, contact_, x, u);
  }
  const Signals& signals = data.dynamics->signals;
  data.Lz.setZero();
  data.Lzz.setZero();
  const Eigen::Index ldo = data.Lzz.rows();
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
    int b = d.col_begin;
    int n = d.col_end - d.col_begin;
    if (d.identity_col >= 0) {
      // R = [A on dense_begin..dense_end) + [I on identity_col..): R^T W^2 R has the blocks
      // A^T W^2 A, W^2 A (and its transpose) and the diagonal W^2.
      const int ci = d.identity_col;
      assert(d.dense_end <= ci || ci + nr <= d.dense_begin);
      data.Lz.segment(ci, nr) += d.weighted_r;
      data.Lzz.diagonal().segment(ci, nr) += d.scaled_w2;
      b = d.dense_begin;
      n = d.dense_end - d.dense_begin;
      if (n <= 0) continue;
      double* S = d.weighted_R.data();  // (W^2 A)^T, n x nr packed
      add_gauss_newton(d.R.data() + b * d.R.rows(), d.R.rows(), nr, n, d.scaled_w2.data(),
                       d.weighted_r.data(), S, data.Lzz.data() + b * ldo + b, ldo,
                       data.Lz.data() + b);
      // The cross blocks W^2 A (rows ci.., columns b..) and its transpose.
      for (int k = 0; k < nr; ++k) {
        const double* s = S + static_cast<Eigen::Index>(k) * n;
        double* col = data.Lzz.data() + (ci + k) * ldo + b;  // Lzz(b.., ci + k)
        for (int j = 0; j < n; ++j) {
          col[j] += s[j];
          data.Lzz(ci + k, b + j) += s[j];
        }
      }
      continue;
    }
    if (n <= 0) continue;
    add_gauss_newton(d.R.data() + b * d.R.rows(), d.R.rows(), nr, n, d.scaled_w2.data(),
                     d.weighted_r.data(), d.weighted_R.data(), data.Lzz.data() + b * ldo + b, ldo,
                     data.Lz.data() + b);
  }
  // The products above filled the lower triangle: mirror it.
  for (Eigen::Index j = 1; j < ldo; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) data.Lzz(i, j) = data.Lzz(j, i);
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
