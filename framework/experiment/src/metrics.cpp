#include "ffmpc/experiment/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::experiment {

void MetricsSettings::declare(Declaration<MetricsSettings>& d) {
  d.key("start", &MetricsSettings::start)
      .bounds(non_negative())
      .unit("s")
      .doc("cycles before it only feed the filters");
  d.key("filter_window", &MetricsSettings::filter_window)
      .bounds(in(1.0, 100000.0))
      .doc("samples of the causal moving average (1: no filter)");
  d.key("break_threshold", &MetricsSettings::break_threshold)
      .bounds(non_negative())
      .unit("N")
      .doc("a contact force below it is a contact break");
  d.key("period", &MetricsSettings::period)
      .bounds(non_negative())
      .unit("s")
      .doc("> 0: the errors per period from start too (the polishing circle's 2 pi / omega)");
  d.key("push_window", &MetricsSettings::push_window)
      .bounds(non_negative())
      .unit("s")
      .doc("after a push ends, the time that counts as its aftermath");
}

Result<MetricsSettings> read_metrics_settings(const ConfigView& root) {
  const std::optional<ConfigView> view = FFMPC_TRY(root.optional_table("metrics"));
  if (!view) return MetricsSettings{};
  const MetricsSettings m = FFMPC_TRY(parse<MetricsSettings>(*view));
  FFMPC_TRY(view->finish());
  return m;
}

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
      nu_(nu) {
  assert(settings.period >= 0.0 && settings.push_window >= 0.0);
  // Growing the per-period sums past this allocates once per period, never per cycle.
  periods_.reserve(64);
}

void MetricsAccumulator::Sums::add(double dp, double dlambda) {
  position += dp;
  force += dlambda;
  ++cycles;
}

TrackingErrors MetricsAccumulator::errors_of(const Sums& sums) {
  TrackingErrors e;
  e.cycles = sums.cycles;
  if (sums.cycles == 0) return e;
  const double n = static_cast<double>(sums.cycles);
  e.position_error_mm = 1e3 * sums.position / (2.0 * n);
  e.force_error_n = sums.force / n;
  return e;
}

void MetricsAccumulator::add(const MetricsSample& s) {
  assert(s.tau_meas.size() == nu_ && s.tau_des.size() == nu_);
  const Eigen::Vector3d p = position_.push(s.p);
  scratch_[0] = s.lambda_z;
  const double lambda = force_.push(scratch_)[0];
  const Eigen::VectorXd& tau = torque_.push(s.tau_meas);
  const Eigen::VectorXd& tau_des = torque_des_.push(s.tau_des);
  if (s.t < settings_.start) return;
  ++cycles_;
  const double dp = std::abs(p.x() - s.p_ref.x()) + std::abs(p.y() - s.p_ref.y());
  const double dlambda = std::abs(lambda - s.lambda_ref_z);
  sum_position_ += dp;
  sum_force_ += dlambda;
  if (settings_.period > 0.0) {
    // A plant's clock is a cycle count times its period: times within 1e-9 s are one time.
    const auto k =
        static_cast<std::size_t>(std::floor((s.t - settings_.start) / settings_.period + 1e-9));
    if (periods_.size() <= k) periods_.resize(k + 1);
    periods_[k].add(dp, dlambda);
  }
  if (s.pushed) {
    pushed_ = true;
    last_push_t_ = s.t;
    during_push_.add(dp, dlambda);
  } else if (pushed_ && s.t - last_push_t_ <= settings_.push_window + 1e-9) {
    after_push_.add(dp, dlambda);
  } else {
    clear_.add(dp, dlambda);
  }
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
  // The last period is still open: the run ended inside it.
  for (std::size_t k = 0; k + 1 < periods_.size(); ++k) m.periods.push_back(errors_of(periods_[k]));
  if (pushed_) {
    m.pushes = PushErrors{errors_of(during_push_), errors_of(after_push_), errors_of(clear_)};
  }
  return m;
}

PeriodStats period_stats(const std::vector<TrackingErrors>& periods) {
  PeriodStats st;
  if (periods.empty()) return st;
  const double n = static_cast<double>(periods.size());
  for (const TrackingErrors& e : periods) {
    st.position_mean_mm += e.position_error_mm / n;
    st.force_mean_n += e.force_error_n / n;
  }
  for (const TrackingErrors& e : periods) {
    st.position_std_mm += (e.position_error_mm - st.position_mean_mm) *
                          (e.position_error_mm - st.position_mean_mm) / n;
    st.force_std_n += (e.force_error_n - st.force_mean_n) * (e.force_error_n - st.force_mean_n) / n;
  }
  st.position_std_mm = std::sqrt(st.position_std_mm);
  st.force_std_n = std::sqrt(st.force_std_n);
  return st;
}

}  // namespace ffmpc::experiment
