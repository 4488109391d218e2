#include "ffmpc/mpc/plan_prediction.hpp"

#include <cassert>
#include <cstddef>

#include "ffmpc/multibody/kinematics.hpp"

namespace ffmpc::mpc {

PlanPrediction::PlanPrediction(const Formulation& formulation, int horizon)
    : formulation_(&formulation),
      dynamics_(formulation.dynamics()->make_data()),
      times_(Eigen::VectorXd::Zero(horizon + 1)),
      positions_(Eigen::Matrix3Xd::Zero(3, horizon + 1)),
      forces_(Eigen::Matrix3Xd::Zero(3, horizon + 1)),
      q_(Eigen::MatrixXd::Zero(formulation.state()->nq(), horizon + 1)) {}

void PlanPrediction::evaluate(const solver::Plan& plan, const ocp::Problem& problem) {
  const int N = plan.horizon();
  assert(N + 1 == nodes() && problem.horizon() == N);
  const ocp::Dynamics& dynamics = *formulation_->dynamics();
  const ocp::Signals& signals = dynamics_->signals;
  const ocp::ContactFrame& contact = dynamics.signal_layout().contact;
  const bool has_force = signals.has(ocp::Signal::lambda);
  const int nq = formulation_->state()->nq();
  double time = plan.start_time;
  for (int k = 0; k <= N; ++k) {
    const auto node = static_cast<std::size_t>(k);
    const ocp::ContactMode& mode =
        k < N ? problem.running(k).contact() : problem.terminal().contact();
    dynamics.calc(*dynamics_, mode, plan.xs[node],
                  plan.us[static_cast<std::size_t>(k < N ? k : N - 1)]);
    // calc left the kinematics at the node's (q, v) (ocp/signals.hpp).
    assert(signals.kinematics != nullptr);
    times_[k] = time;
    positions_.col(k) =
        multibody::update_frame_placement(formulation_->model(), *signals.kinematics, contact.frame)
            .translation;
    forces_.col(k).setZero();
    if (has_force && mode.active) {
      const Eigen::VectorXd& lambda = signals.value(ocp::Signal::lambda);
      for (int i = 0; i < contact.naxes; ++i) {
        forces_(contact.axes[static_cast<std::size_t>(i)], k) = lambda[i];
      }
    }
    q_.col(k) = plan.xs[node].head(nq);
    if (k < N) time += plan.dt[node];
  }
}

}  // namespace ffmpc::mpc
