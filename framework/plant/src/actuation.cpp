#include "ffmpc/plant/actuation.hpp"

#include <cassert>
#include <cmath>

namespace ffmpc::plant {

Eigen::VectorXd reference_torque_noise() {
  Eigen::VectorXd sigma(6);
  sigma << 0.03, 0.03, 0.02, 0.02, 0.01, 0.01;
  return sigma;
}

ActuationModel::ActuationModel(const ActuationSettings& settings, int nv)
    : settings_(settings),
      nv_(nv),
      scale_(Eigen::VectorXd::Ones(nv)),
      offset_(Eigen::VectorXd::Zero(nv)),
      delay_(settings.delay_cycles, nv) {
  assert(settings.delay_cycles >= 0);
  assert(!settings.noise || settings.noise->sigma.size() == nv);
}

void ActuationModel::reset(Rng& rng) {
  if (settings_.bias) {
    const auto& [a_low, a_high] = settings_.bias->scale;
    const auto& [b_low, b_high] = settings_.bias->offset;
    for (int i = 0; i < nv_; ++i) scale_[i] = rng.uniform(a_low, a_high);
    for (int i = 0; i < nv_; ++i) offset_[i] = rng.uniform(b_low, b_high);
  } else {
    scale_.setOnes();
    offset_.setZero();
  }
  delay_primed_ = false;
}

void ActuationModel::apply(const Eigen::Ref<const Eigen::VectorXd>& motor_torque,
                           const Eigen::Ref<const Eigen::VectorXd>& measured_velocity, Rng& rng,
                           Eigen::Ref<Eigen::VectorXd> applied_torque) {
  assert(motor_torque.size() == nv_ && measured_velocity.size() == nv_ &&
         applied_torque.size() == nv_);
  if (!delay_primed_) {
    delay_.fill(motor_torque);
    delay_primed_ = true;
  }
  const Eigen::VectorXd& delayed = delay_.push(motor_torque);
  // The reference's order: bias, noise, static friction, viscous friction.
  applied_torque = scale_.cwiseProduct(delayed) + offset_;
  if (settings_.noise) {
    for (int i = 0; i < nv_; ++i) applied_torque[i] += settings_.noise->sigma[i] * rng.normal();
  }
  if (settings_.static_friction) {
    const auto& [mu, k] = *settings_.static_friction;
    for (int i = 0; i < nv_; ++i) applied_torque[i] -= mu * std::tanh(k * measured_velocity[i]);
  }
  if (settings_.viscous_friction) {
    applied_torque -= settings_.viscous_friction->coefficient * measured_velocity;
  }
}

}  // namespace ffmpc::plant
