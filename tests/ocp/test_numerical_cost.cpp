// A cost term that implements only calc is differentiated numerically by the default
// Cost::calc_diff: its R equals the analytic R of the same term, for every term of the iiwa reach
// problem (frame placement, velocity, state and torque terms), and the checker passes it.
#include <gtest/gtest.h>

#include "ffmpc/testing/derivatives.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace ffmpc::ocp {
namespace {

// The term it wraps, without calc_diff.
class CalcOnly final : public Cost {
 public:
  explicit CalcOnly(std::unique_ptr<Cost> inner)
      : Cost(inner->nr(), static_cast<int>(inner->reference().size())), inner_(std::move(inner)) {}
  CalcOnly(const CalcOnly& other) : Cost(other), inner_(other.inner_->clone()) {}
  [[nodiscard]] Status check(const SignalLayout& layout) const override {
    return inner_->check(layout);
  }
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const override {
    return inner_->make_data(layout);
  }
  void calc(CostData& d, const Signals& s) const override { inner_->calc(d, s); }
  [[nodiscard]] std::unique_ptr<Cost> clone() const override {
    return std::make_unique<CalcOnly>(*this);
  }

 private:
  std::unique_ptr<Cost> inner_;
};

TEST(NumericalCostDerivatives, EqualTheAnalyticOnesOfEveryTerm) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  const Action& node = problem.running(0);
  const Dynamics& dynamics = node.dynamics();
  const std::vector<ContactMode> modes{ContactMode{}};
  const auto points =
      testing::random_points(problem.x0(), Eigen::VectorXd::Constant(7, 3.0), modes, {3, 5, 0.3});
  auto d = dynamics.make_data();
  ASSERT_GT(node.cost_count(), 2u);
  for (std::size_t i = 0; i < node.cost_count(); ++i) {
    const Cost& analytic = node.cost(i);
    const CalcOnly numerical(analytic.clone());
    auto a = analytic.make_data(dynamics.signal_layout());
    auto n = numerical.make_data(dynamics.signal_layout());
    for (const auto& p : points) {
      dynamics.calc(*d, p.contact, p.x, p.u);
      dynamics.calc_diff(*d, p.contact, p.x, p.u);
      analytic.calc(*a, d->signals);
      analytic.calc_diff(*a, d->signals);
      numerical.calc(*n, d->signals);
      numerical.calc_diff(*n, d->signals);
      EXPECT_EQ(n->r, a->r) << node.cost_name(i);
      const double scale = std::max(1.0, a->R.cwiseAbs().maxCoeff());
      EXPECT_LT((n->R - a->R).cwiseAbs().maxCoeff() / scale, 1e-7)
          << node.cost_name(i) << "\nanalytic\n"
          << a->R << "\nnumerical\n"
          << n->R;
    }
    const auto report = testing::check_cost(numerical, dynamics, points);
    EXPECT_TRUE(report.passes(1e-6)) << node.cost_name(i) << "\n" << report.to_string(1e-6);
  }
}

}  // namespace
}  // namespace ffmpc::ocp
