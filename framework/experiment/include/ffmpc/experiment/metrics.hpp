#pragma once
// The polishing study's metrics (section VI, eq. 34-35), computed as the reference implementation
// did: over the plant cycles with t >= start (3 s, the circle), on the plant's true contact force,
// after a 20-sample causal moving average of the measured signals (position, force, torque) and
// of the desired torque (so that E_tau compares two signals with the same filter lag); the
// position and force references are not filtered.
//   E_P     mean over time and over the x, y axes of |p - p_ref|, in mm (per-axis, not a norm)
//   E_lambda mean |lambda_z - lambda_ref_z| (N)
//   lambda_max max |lambda_z| (N)
//   t_break  % of plant cycles with lambda_z <= 1e-3 N (contact lost)
//   E_tau   mean over time and joints of |MA(tau_meas) - MA(tau_des)| (N m)
// Two breakdowns of E_P and E_lambda, over the same cycles and filtered signals:
//   per period  with `period` > 0, over each period [start + k T, start + (k+1) T) that the run
//               completed (the polishing circles; the paper's Table V reports their mean and std)
//   per push    in runs with external pushes: while a push acts, in the `push_window` seconds
//               after one ends, and in the remaining cycles
// Streaming: samples are added one plant cycle at a time, so that a run stopped early (SIGINT)
// still reports the metrics of what ran.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"

namespace ffmpc::experiment {

struct MetricsSettings {
  double start = 3.0;             // s; cycles before it only feed the filters
  int filter_window = 20;         // samples of the causal moving average (1 = no filter)
  double break_threshold = 1e-3;  // N
  double period = 0.0;            // s; > 0: errors per period from start (0: none)
  double push_window = 0.5;       // s after a push ends that count as its aftermath
  static void declare(Declaration<MetricsSettings>& d);
};

// [metrics] of a config, every key optional (the defaults above; docs/config.md).
[[nodiscard]] Result<MetricsSettings> read_metrics_settings(const ConfigView& root);

// One plant cycle, world axes (a caller keeps one and refills it: no allocation per cycle).
struct MetricsSample {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // contact-frame position (true)
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();  // its reference
  double lambda_z = 0.0;                            // true contact force, z
  double lambda_ref_z = 0.0;
  Eigen::VectorXd tau_meas;  // torque applied (tau hat), nu
  Eigen::VectorXd tau_des;   // controller's desired torque, nu
  bool pushed = false;       // an external push acts during this cycle
};

// E_P and E_lambda over a subset of the cycles.
struct TrackingErrors {
  double position_error_mm = 0.0;
  double force_error_n = 0.0;
  std::size_t cycles = 0;
};

struct PushErrors {
  TrackingErrors during;  // a push acts
  TrackingErrors after;   // within push_window of a push's end
  TrackingErrors clear;   // the other cycles
};

struct Metrics {
  double position_error_mm = 0.0;       // E_P
  double force_error_n = 0.0;           // E_lambda
  double force_max_n = 0.0;             // lambda_max
  double break_pct = 0.0;               // t_break
  double torque_error_nm = 0.0;         // E_tau
  std::size_t cycles = 0;               // cycles with t >= start
  std::vector<TrackingErrors> periods;  // each completed period, in order (period > 0)
  std::optional<PushErrors> pushes;     // when a push acted at t >= start
};

// Mean and standard deviation (over n, as the study's tables) of the periods' errors.
struct PeriodStats {
  double position_mean_mm = 0.0;
  double position_std_mm = 0.0;
  double force_mean_n = 0.0;
  double force_std_n = 0.0;
};
[[nodiscard]] PeriodStats period_stats(const std::vector<TrackingErrors>& periods);

// Causal moving average over the last `window` samples (fewer at the start, so that the first
// output is the first sample). Allocates only at construction.
class MovingAverage {
 public:
  MovingAverage(int dimension, int window);
  // Pushes a sample and returns the average of the last min(count, window) samples.
  const Eigen::VectorXd& push(const Eigen::Ref<const Eigen::VectorXd>& sample);

 private:
  Eigen::MatrixXd buffer_;  // dimension x window, ring
  Eigen::VectorXd sum_;
  Eigen::VectorXd mean_;
  int next_ = 0;
  int count_ = 0;
};

class MetricsAccumulator {
 public:
  MetricsAccumulator(int nu, MetricsSettings settings = {});
  void add(const MetricsSample& sample);
  [[nodiscard]] Metrics result() const;

 private:
  MetricsSettings settings_;
  MovingAverage position_;
  MovingAverage force_;
  MovingAverage torque_;
  MovingAverage torque_des_;
  Eigen::VectorXd scratch_;
  // Sums of |dp_x| + |dp_y| (m) and |dlambda| (N) with their cycle count, turned into errors by
  // errors_of.
  struct Sums {
    double position = 0.0;
    double force = 0.0;
    std::size_t cycles = 0;
    void add(double dp, double dlambda);
  };
  [[nodiscard]] static TrackingErrors errors_of(const Sums& sums);
  std::vector<Sums> periods_;  // the last one is still open
  Sums during_push_, after_push_, clear_;
  bool pushed_ = false;
  double last_push_t_ = 0.0;  // time of the last pushed cycle
  std::size_t cycles_ = 0;
  int nu_;
  double sum_position_ = 0.0;  // sum of |dp_x| + |dp_y| in m
  double sum_force_ = 0.0;
  double max_force_ = 0.0;
  std::size_t broken_ = 0;
  double sum_torque_ = 0.0;
};

}  // namespace ffmpc::experiment
