#include "ffmpc/experiment/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ffmpc::experiment {
namespace {

TEST(MovingAverage, AveragesTheAvailableSamplesThenTheLastWindow) {
  MovingAverage ma(1, 3);
  Eigen::VectorXd x(1);
  const double in[] = {3.0, 6.0, 9.0, 12.0, 0.0};
  const double expected[] = {3.0, 4.5, 6.0, 9.0, 7.0};
  for (int i = 0; i < 5; ++i) {
    x[0] = in[i];
    EXPECT_DOUBLE_EQ(ma.push(x)[0], expected[i]) << i;
  }
}

TEST(MovingAverage, StaysExactOverManyLaps) {
  MovingAverage ma(2, 20);
  Eigen::VectorXd x(2);
  for (int i = 0; i < 100000; ++i) {
    x << 1e3 * ((i % 7) - 3), 0.1;
    ma.push(x);
  }
  x << 5.0, 0.1;
  for (int i = 0; i < 20; ++i) ma.push(x);
  EXPECT_NEAR(ma.push(x)[0], 5.0, 1e-12);
  EXPECT_NEAR(ma.push(x)[1], 0.1, 1e-15);
}

MetricsSample sample(double t, double px, double py, double lambda, double tau0) {
  MetricsSample s;
  s.t = t;
  s.p << px, py, 0.3;
  s.p_ref << 0.0, 0.0, 0.0;
  s.lambda_z = lambda;
  s.lambda_ref_z = 50.0;
  s.tau_meas = Eigen::VectorXd::Zero(2);
  s.tau_meas[0] = tau0;
  s.tau_des = Eigen::VectorXd::Zero(2);
  s.tau_des[1] = 1.0;
  return s;
}

// Hand computation, no filter (window 1): four cycles at t >= 3 s.
TEST(Metrics, MatchesAHandComputationWithoutFilter) {
  MetricsAccumulator acc(2, {.start = 3.0, .filter_window = 1, .break_threshold = 1e-3});
  acc.add(sample(2.9, 1.0, 1.0, 0.0, 100.0));  // before the start: ignored
  acc.add(sample(3.0, 0.001, -0.002, 48.0, 0.5));
  acc.add(sample(3.1, -0.003, 0.0, 53.0, 0.5));
  acc.add(sample(3.2, 0.0, 0.004, 0.0, -0.5));
  acc.add(sample(3.3, 0.002, 0.002, 0.0005, 0.5));
  const Metrics m = acc.result();
  EXPECT_EQ(m.cycles, 4u);
  // |dx| + |dy| = 3, 3, 4, 4 mm over 8 axis samples.
  EXPECT_NEAR(m.position_error_mm, 14.0 / 8.0, 1e-12);
  // |lambda - 50| = 2, 3, 50, 49.9995.
  EXPECT_NEAR(m.force_error_n, (2.0 + 3.0 + 50.0 + 49.9995) / 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.force_max_n, 53.0);
  EXPECT_DOUBLE_EQ(m.break_pct, 50.0);
  // |tau - tau_des| summed over 2 joints = 1.5 each cycle, mean over 8 joint samples.
  EXPECT_NEAR(m.torque_error_nm, 6.0 / 8.0, 1e-12);
}

// With the filter the cycles before the start feed the average: a force of 0 then 40 N, window 2.
TEST(Metrics, FiltersMeasuredSignalsCausallyBeforeComparing) {
  MetricsAccumulator acc(2, {.start = 3.0, .filter_window = 2, .break_threshold = 1e-3});
  acc.add(sample(2.99, 0.0, 0.0, 0.0, 0.0));
  acc.add(sample(3.0, 0.002, 0.0, 40.0, 0.0));   // filtered: p_x 1 mm, lambda 20 N
  acc.add(sample(3.01, 0.002, 0.0, 40.0, 0.0));  // filtered: p_x 2 mm, lambda 40 N
  const Metrics m = acc.result();
  EXPECT_EQ(m.cycles, 2u);
  EXPECT_NEAR(m.position_error_mm, (1.0 + 2.0) / 4.0, 1e-12);
  EXPECT_NEAR(m.force_error_n, (30.0 + 10.0) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.force_max_n, 40.0);
  EXPECT_DOUBLE_EQ(m.break_pct, 0.0);
  EXPECT_NEAR(m.torque_error_nm, 1.0 / 2.0, 1e-12);  // tau_des_1 = 1 vs 0 throughout
}

// E_tau filters the desired torque as it filters the measured one: a measured torque that follows
// a stepping command exactly has no error (comparing it with the raw command would count the
// filter's lag), and a one-cycle lag is counted once, through the filtered signals.
TEST(Metrics, FiltersTheDesiredTorqueLikeTheMeasuredOne) {
  const MetricsSettings settings{.start = 3.0, .filter_window = 2, .break_threshold = 1e-3};
  MetricsAccumulator exact(1, settings);
  MetricsAccumulator lagged(1, settings);
  const double command[] = {0.0, 0.0, 4.0, 4.0, 8.0, 8.0};
  for (int i = 0; i < 6; ++i) {
    MetricsSample s = sample(2.99 + 0.01 * i, 0.0, 0.0, 50.0, 0.0);
    s.tau_des = Eigen::VectorXd::Constant(1, command[i]);
    s.tau_meas = s.tau_des;
    exact.add(s);
    s.tau_meas[0] = i > 0 ? command[i - 1] : 0.0;
    lagged.add(s);
  }
  EXPECT_EQ(exact.result().cycles, 5u);
  EXPECT_NEAR(exact.result().torque_error_nm, 0.0, 1e-12);
  // Filtered command (window 2): 0, 2, 4, 6, 8 from t = 3 s; filtered lagged torque: 0, 0, 2, 4,
  // 6. Errors 0, 2, 2, 2, 2.
  EXPECT_NEAR(lagged.result().torque_error_nm, 8.0 / 5.0, 1e-12);
}

// A synthetic log of 100 Hz samples from 2 s to 6.27 s, period 0.5 s from 3 s: in period k the
// x error is (k + 1) mm and the force error (k + 0.5) N, so the periods' errors are known. The
// run ends inside its seventh period, which is not reported.
TEST(Metrics, ReportsTheErrorsOfEachCompletedPeriod) {
  MetricsAccumulator acc(2, {.start = 3.0, .filter_window = 1, .period = 0.5});
  for (int i = 200; i <= 627; ++i) {
    const double t = i / 100.0;
    const int k = t < 3.0 ? 0 : static_cast<int>(std::floor((t - 3.0) / 0.5 + 1e-9));
    acc.add(sample(t, 1e-3 * (k + 1), 0.0, 50.0 + (k + 0.5), 0.0));
  }
  const Metrics m = acc.result();
  ASSERT_EQ(m.periods.size(), 6u);
  for (std::size_t k = 0; k < m.periods.size(); ++k) {
    EXPECT_EQ(m.periods[k].cycles, 50u) << k;
    EXPECT_NEAR(m.periods[k].position_error_mm, (k + 1) / 2.0, 1e-9) << k;  // over x and y
    EXPECT_NEAR(m.periods[k].force_error_n, k + 0.5, 1e-9) << k;
  }
  const PeriodStats st = period_stats(m.periods);
  EXPECT_NEAR(st.position_mean_mm, 1.75, 1e-9);  // (1 + ... + 6) / 2 / 6
  EXPECT_NEAR(st.force_mean_n, 3.0, 1e-9);
  // Population std of 0.5, 1, ..., 3 and of 0.5, 1.5, ..., 5.5: sqrt(35/12)/2 and sqrt(35/12).
  EXPECT_NEAR(st.position_std_mm, std::sqrt(35.0 / 12.0) / 2.0, 1e-9);
  EXPECT_NEAR(st.force_std_n, std::sqrt(35.0 / 12.0), 1e-9);
  EXPECT_FALSE(m.pushes.has_value());
}

TEST(Metrics, HasNoPeriodsWithoutAPeriod) {
  MetricsAccumulator acc(2, {.filter_window = 1});
  for (int i = 0; i < 700; ++i) acc.add(sample(i / 100.0, 0.0, 0.0, 50.0, 0.0));
  EXPECT_TRUE(acc.result().periods.empty());
}

// Cycles at 3.20-3.29 s are pushed (x error 4 mm), the 0.1 s after the push (3.30-3.39 s) recover
// (2 mm), the others are clear (1 mm, force error 1 N everywhere but 5 N while pushed).
TEST(Metrics, SplitsTheErrorsDuringAfterAndClearOfPushes) {
  MetricsAccumulator acc(2, {.start = 3.0, .filter_window = 1, .push_window = 0.1});
  for (int i = 290; i < 400; ++i) {
    const double t = i / 100.0;
    const bool pushed = i >= 320 && i < 330;
    const bool after = i >= 330 && i < 340;
    MetricsSample s = sample(t,
                             1e-3 * (pushed  ? 4.0
                                     : after ? 2.0
                                             : 1.0),
                             0.0, pushed ? 55.0 : 51.0, 0.0);
    s.pushed = pushed;
    acc.add(s);
  }
  const Metrics m = acc.result();
  ASSERT_TRUE(m.pushes.has_value());
  EXPECT_EQ(m.pushes->during.cycles, 10u);
  EXPECT_NEAR(m.pushes->during.position_error_mm, 2.0, 1e-9);
  EXPECT_NEAR(m.pushes->during.force_error_n, 5.0, 1e-9);
  EXPECT_EQ(m.pushes->after.cycles, 10u);
  EXPECT_NEAR(m.pushes->after.position_error_mm, 1.0, 1e-9);
  EXPECT_EQ(m.pushes->clear.cycles, 80u);  // 3.00-3.19 and 3.40-3.99 s
  EXPECT_NEAR(m.pushes->clear.position_error_mm, 0.5, 1e-9);
  EXPECT_NEAR(m.pushes->clear.force_error_n, 1.0, 1e-9);
  EXPECT_EQ(m.cycles, 100u);
}

TEST(Metrics, AreZeroWhenNothingReachedTheStart) {
  MetricsAccumulator acc(2);
  acc.add(sample(1.0, 1.0, 1.0, 0.0, 1.0));
  const Metrics m = acc.result();
  EXPECT_EQ(m.cycles, 0u);
  EXPECT_EQ(m.position_error_mm, 0.0);
}

}  // namespace
}  // namespace ffmpc::experiment
