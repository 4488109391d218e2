#include "ffmpc/multibody/static_torque.hpp"

#include "rnea_impl.hpp"

namespace ffmpc::multibody {

// Eq. (25.3): the torque that holds the robot still against gravity and the contact force.
const Eigen::VectorXd& static_torque(const Model& model, Data& data, const ConstVectorRef& q,
                                     const ExternalForce& force) {
  detail::rnea_into(model, data, q, nullptr, nullptr, &force, data.tau);
  return data.tau;
}

void compute_static_torque_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                       const ExternalForce& force) {
  detail::rnea_derivatives(model, data, q, nullptr, nullptr, &force, false);
}

}  // namespace ffmpc::multibody
