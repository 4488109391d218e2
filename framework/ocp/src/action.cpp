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
  return data;
}

void Action::calc(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& u) const {
  assert(data.costs.size() == costs_.size() && "make_data after the last add_cost");
  if (terminal_) {
    dynamics_->calc(*data.dynamics, contact_, x, data.u_terminal);
  } else {
    assert(u.size() == nu());
    dynamics_->calc(*data.dynamics, contact_, x, u);
  }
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

void Action::calc_diff(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& u) const {
  if (terminal_) {
    dynamics_->calc_diff(*data.dynamics, contact_, x, data.u_terminal);
  } else {
    dynamics_->calc_diff(*data.dynamics, contact_, x, u);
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
    d.scaled_w2 = c * cost.axes_weights().array().square();
    d.weighted_r = d.scaled_w2.cwiseProduct(d.r);
    int b = d.col_begin;
    int n = d.col_end - d.col_begin;
    if (d.identity_col >= 0) {
      // R = [A on dense_begin..dense_end) + [I on identity_col..): R^T W^2 R has the blocks
      // A^T W^2 A, W^2 A (and its transpose) and the diagonal W^2.
      const int ci = d.identity_col;
      const int nr = cost.nr();
      assert(d.dense_end <= ci || ci + nr <= d.dense_begin);
      data.Lz.segment(ci, nr) += d.weighted_r;
      data.Lzz.diagonal().segment(ci, nr) += d.scaled_w2;
      b = d.dense_begin;
      n = d.dense_end - d.dense_begin;
      if (n <= 0) continue;
      const auto A = d.R.middleCols(b, n);
      auto WA = d.weighted_R.middleCols(b, n);
      WA.noalias() = d.scaled_w2.asDiagonal() * A;
      data.Lzz.block(ci, b, nr, n) += WA;
      data.Lzz.block(b, ci, n, nr) += WA.transpose();
      data.Lz.segment(b, n).noalias() += A.transpose() * d.weighted_r;
      data.Lzz.block(b, b, n, n).noalias() += A.transpose() * WA;
      continue;
    }
    if (n <= 0) continue;
    d.weighted_R.middleCols(b, n).noalias() = d.scaled_w2.asDiagonal() * d.R.middleCols(b, n);
    data.Lz.segment(b, n).noalias() += d.R.middleCols(b, n).transpose() * d.weighted_r;
    data.Lzz.block(b, b, n, n).noalias() +=
        d.R.middleCols(b, n).transpose() * d.weighted_R.middleCols(b, n);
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
