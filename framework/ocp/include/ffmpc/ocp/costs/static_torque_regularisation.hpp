#pragma once
// Regularisation of a torque signal around the static torque under the contact force
// (eq. 25.3 with s = tau, eq. 28 with s = w, the torque_feedback input):
//   r = s - tau_g(q, lambda),   tau_g(q, lambda) = g(q) - J_c(q)^T S lambda
// with J_c the contact frame's LOCAL_WORLD_ALIGNED Jacobian and S the force axes of the
// formulation's contact (SignalLayout::contact). Without a lambda signal, tau_g = g(q).
// The reference is unused (size 0). tau_g and its derivatives come from a gravity-only
// recursion over the subtrees on the joint placements the dynamics computed (signals.kinematics,
// read only): no second RNEA pass, no multibody Data of its own. The model must have one
// coordinate per joint (the joint types of multibody::Model all have).
#include <memory>

#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/cost.hpp"

namespace ffmpc::ocp {

class StaticTorqueRegularisation final : public Cost {
 public:
  // signal: Signal::tau or Signal::w.
  StaticTorqueRegularisation(std::shared_ptr<const multibody::Model> model, Signal signal);
  [[nodiscard]] Signal signal() const { return signal_; }

  [[nodiscard]] Status check(const SignalLayout& layout) const override;
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const override;
  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
  // Its signal, q and lambda chains (calc left the per-joint terms in its data).
  [[nodiscard]] DerivativeNeeds derivative_needs() const override {
    return DerivativeNeeds::of({signal_, Signal::q, Signal::lambda}, false);
  }

 private:
  std::shared_ptr<const multibody::Model> model_;
  Signal signal_;
};

}  // namespace ffmpc::ocp
