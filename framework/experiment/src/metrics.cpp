#include "ffmpc/experiment/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::experiment {

MovingAverage::MovingAverage(int dimension, int window)
    : buffer_(Eigen::MatrixXd::Zero(dimension, window)),
      sum_(Eigen::VectorXd::Zero(dimension)),
      mean_(Eigen::VectorXd::Zero(dimension)) {
  assert(window >= 1);
}

const Eigen::VectorXd& MovingAverage::push(const Eigen::Ref<const Eigen::VectorXd>& sample) {
  assert(sample.size() == sum_.size());
  const int window = static_cast<int>(buffer_.cols());
  if (count_ == window) {
    sum_ -= buffer_.col(next_);
  } else {
    ++count_;
  }
  buffer_.col(next_) = sample;
  sum_ += sample;
  next_ = (next_ + 1) % window;
  // Re-summing from the buffer once per lap bounds the round-off drift of the running sum.
  if (next_ == 0) sum_ = buffer_.rowwise().sum();
  mean_ = sum_ / static_cast<double>(count_);
  return mean_;
}

MetricsAccumulator::MetricsAccumulator(int nu, MetricsSettings settings)
    : settings_(settings),
      position_(3, settings.filter_window),
      force_(1, settings.filter_window),
      torque_(nu, settings.filter_window),
      torque_des_(nu, settings.filter_window),
      scratch_(1),
      nu_(nu) {}

void MetricsAccumulator::add(const MetricsSample& s) {
  assert(s.tau_meas.size() == nu_ && s.tau_des.size() == nu_);
  const Eigen::Vector3d p = position_.push(s.p);
  scratch_[0] = s.lambda_z;
  const double lambda = force_.push(scratch_)[0];
  const Eigen::VectorXd& tau = torque_.push(s.tau_meas);
  const Eigen::VectorXd& tau_des = torque_des_.push(s.tau_des);
  if (s.t < settings_.start) return;
  ++cycles_;
  sum_position_ += std::abs(p.x() - s.p_ref.x()) + std::abs(p.y() - s.p_ref.y());
  sum_force_ += std::abs(lambda - s.lambda_ref_z);
  max_force_ = std::max(max_force_, std::abs(lambda));
  if (lambda <= settings_.break_threshold) ++broken_;
  sum_torque_ += (tau - tau_des).cwiseAbs().sum();
}

Metrics MetricsAccumulator::result() const {
  Metrics m;
  m.cycles = cycles_;
  if (cycles_ == 0) return m;
  const double n = static_cast<double>(cycles_);
  m.position_error_mm = 1e3 * sum_position_ / (2.0 * n);
  m.force_error_n = sum_force_ / n;
  m.force_max_n = max_force_;
  m.break_pct = 100.0 * static_cast<double>(broken_) / n;
  m.torque_error_nm = sum_torque_ / (n * static_cast<double>(nu_));
  return m;
}

}  // namespace ffmpc::experiment
