#include "ffmpc/plant/torque_pid.hpp"

#include <cassert>

namespace ffmpc::plant {

TorquePid::TorquePid(const PidGains& gains, int nv, double period)
    : gains_(gains),
      period_(period),
      error_(Eigen::VectorXd::Zero(nv)),
      error_sum_(Eigen::VectorXd::Zero(nv)),
      previous_measured_(Eigen::VectorXd::Zero(nv)) {
  assert(period > 0.0);
}

void TorquePid::reset() {
  error_sum_.setZero();
  started_ = false;
}

void TorquePid::step(const Eigen::Ref<const Eigen::VectorXd>& desired_torque,
                     const Eigen::Ref<const Eigen::VectorXd>& measured_torque,
                     Eigen::Ref<Eigen::VectorXd> motor_torque, const Eigen::VectorXd* saturation) {
  assert(desired_torque.size() == error_sum_.size() &&
         measured_torque.size() == error_sum_.size() && motor_torque.size() == error_sum_.size());
  if (!started_) {
    previous_measured_ = measured_torque;
    started_ = true;
  }
  error_ = measured_torque - desired_torque;
  if (saturation == nullptr) {
    error_sum_ += error_;
  } else {
    assert(saturation->size() == error_sum_.size());
    // The integral's push on the output is -K_I e: skipped where it points into the clamp.
    for (Eigen::Index i = 0; i < error_.size(); ++i) {
      if ((*saturation)[i] * -error_[i] <= 0.0) error_sum_[i] += error_[i];
    }
  }
  motor_torque = desired_torque - gains_.kp * error_ - gains_.ki * error_sum_ -
                 (gains_.kd / period_) * (measured_torque - previous_measured_);
  previous_measured_ = measured_torque;
}

}  // namespace ffmpc::plant
