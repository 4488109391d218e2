#include "ffmpc/ocp/dynamics.hpp"

#include <cassert>

namespace ffmpc::ocp {

DynamicsData::DynamicsData(const Dynamics& dynamics)
    : xnext(Eigen::VectorXd::Zero(dynamics.nx())),
      Fx(Eigen::MatrixXd::Zero(dynamics.ndx(), dynamics.ndx())),
      Fu(Eigen::MatrixXd::Zero(dynamics.ndx(), dynamics.nu())),
      signals(dynamics.signal_layout()) {}

Dynamics::Dynamics(std::shared_ptr<const State> state, int nu, double dt, SignalLayout layout)
    : state_(std::move(state)), nu_(nu), dt_(dt), layout_(layout) {
  assert(state_ != nullptr && nu_ >= 0 && dt_ > 0.0);
  assert(layout_.ndx == state_->ndx() && layout_.nu == nu_);
}

std::unique_ptr<DynamicsData> Dynamics::make_data() const {
  return std::make_unique<DynamicsData>(*this);
}

}  // namespace ffmpc::ocp
