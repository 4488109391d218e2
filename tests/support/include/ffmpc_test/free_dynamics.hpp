#pragma once
// Free-space robot dynamics for tests and benchmarks: x = (q, v), u = tau,
// semi-implicit Euler (eq. 8): v+ = v + dt a, q+ = q + dt v+, a = ABA(q, v, tau).
// Signals: q, v, tau (selections), no contact force. Kinematics: the Data of ABA at (q, v),
// with the joint Jacobians after calc_diff.
#include <memory>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/dynamics.hpp"

namespace ffmpc::test {

class FreeDynamics final : public ocp::Dynamics {
 public:
  FreeDynamics(std::shared_ptr<const multibody::Model> model, double dt);

  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const override;
  void calc(ocp::DynamicsData& d, const ocp::ContactMode& contact,
            const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode& contact,
                 const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) const override;

  [[nodiscard]] const multibody::Model& model() const { return *model_; }

 private:
  std::shared_ptr<const multibody::Model> model_;
};

// The 7-DoF iiwa of robots/iiwa14_ft_shell.urdf (path relative to the source root, the tests'
// working directory).
[[nodiscard]] std::shared_ptr<const multibody::Model> load_iiwa(
    const char* path = "robots/iiwa14_ft_shell.urdf");

}  // namespace ffmpc::test
