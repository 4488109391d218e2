#include "ffmpc/mpc/contact_model.hpp"

namespace ffmpc::mpc {

ContactModelData::ContactModelData(int dim)
    : rate(Eigen::VectorXd::Zero(dim)),
      drate_ddeflection(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dvelocity(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dacceleration(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dlambda(Eigen::MatrixXd::Zero(dim, dim)) {}

ContactModel::ContactModel(const ocp::ContactFrame& contact) : contact_(contact) {}

std::unique_ptr<ContactModelData> ContactModel::make_data() const {
  return std::make_unique<ContactModelData>(dim());
}

}  // namespace ffmpc::mpc
