#pragma once
// Test dynamics with hand-written models: a linear system x+ = A x + B u + c (signals q = x,
// tau = u) and a damped pendulum integrated with semi-implicit Euler (q = theta, v = omega,
// tau = u). Both fill the signals exactly as a formulation does.
#include <memory>

#include <Eigen/Core>

#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/ocp/dynamics.hpp"

namespace ffmpc::test {

class LinearDynamics final : public ocp::Dynamics {
 public:
  LinearDynamics(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd c, double dt);

  void calc(ocp::DynamicsData& d, const ocp::ContactMode& contact,
            const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode& contact,
                 const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) const override;

  Eigen::MatrixXd A, B;
  Eigen::VectorXd c;
};

class PendulumDynamics final : public ocp::Dynamics {
 public:
  PendulumDynamics(double dt, double mass = 1.0, double length = 1.0, double damping = 0.1);

  void calc(ocp::DynamicsData& d, const ocp::ContactMode& contact,
            const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode& contact,
                 const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) const override;

 private:
  double mass_, length_, damping_;
};

// A test cost with an arbitrary affine residual r = Aq q + Atau tau + b on the signals q and tau.
class AffineSignalCost final : public ocp::Cost {
 public:
  AffineSignalCost(Eigen::MatrixXd Aq, Eigen::MatrixXd Atau, Eigen::VectorXd b);
  [[nodiscard]] Status check(const ocp::SignalLayout& layout) const override;
  void calc(ocp::CostData& d, const ocp::Signals& s) const override;
  void calc_diff(ocp::CostData& d, const ocp::Signals& s) const override;
  [[nodiscard]] std::unique_ptr<ocp::Cost> clone() const override;

  Eigen::MatrixXd Aq, Atau;
  Eigen::VectorXd b;
};

}  // namespace ffmpc::test
