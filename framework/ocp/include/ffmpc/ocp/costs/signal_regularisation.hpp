#pragma once
// Regularisation / tracking of one signal around a reference: r = s - s_ref.
// The standard terms of this shape (eq. 25.1, 25.2, 25.6, 29):
//   joint configuration   s = q       ref q_bar (static)
//   joint velocity        s = v       ref 0
//   contact force         s = lambda  ref lambda_bar(t) (set by the task)
//   contact force rate    s = lambda_rate, ref 0 (eq. 29, force_feedback only)
// The reference is a vector of dim(s). Per-joint / per-axis weights are the axes weights.
#include "ffmpc/ocp/cost.hpp"

namespace ffmpc::ocp {

class SignalRegularisation final : public Cost {
 public:
  SignalRegularisation(Signal signal, int dim);

  [[nodiscard]] Signal signal() const { return signal_; }
  [[nodiscard]] Status check(const SignalLayout& layout) const override;
  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
  // The signal's own Jacobian (stored when it is dense), nothing of the kinematics.
  [[nodiscard]] DerivativeNeeds derivative_needs() const override {
    return DerivativeNeeds::of({signal_}, false);
  }

 private:
  Signal signal_;
};

}  // namespace ffmpc::ocp
