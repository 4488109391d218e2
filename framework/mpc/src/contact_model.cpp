#include "ffmpc/mpc/contact_model.hpp"

#include <typeinfo>
#include <utility>

#include "ffmpc/core/log.hpp"
#include "ffmpc/core/type_name.hpp"
#include "ffmpc/ocp/numdiff.hpp"

namespace ffmpc::mpc {

ContactModelData::ContactModelData(int dim)
    : rate(Eigen::VectorXd::Zero(dim)),
      drate_ddeflection(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dvelocity(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dacceleration(Eigen::MatrixXd::Zero(dim, 3)),
      drate_dlambda(Eigen::MatrixXd::Zero(dim, dim)),
      numdiff_rate(Eigen::VectorXd::Zero(dim)),
      numdiff_plus(Eigen::VectorXd::Zero(dim)),
      numdiff_lambda(Eigen::VectorXd::Zero(dim)) {}

ContactModel::ContactModel(const ocp::ContactFrame& contact) : contact_(contact) {}

std::unique_ptr<ContactModelData> ContactModel::make_data() const {
  return std::make_unique<ContactModelData>(dim());
}

void ContactModel::calc_diff(ContactModelData& data, const ContactKinematics& kinematics,
                             const Eigen::Ref<const Eigen::VectorXd>& lambda) const {
  std::call_once(numerical_notice_, [this] {
    log_info(
        "contact model {} is differentiated numerically: central differences of its calc, {} "
        "calls per calc_diff",
        type_name(differentiated_type()), 2 * (9 + dim()) + 1);
  });
  ContactKinematics k = kinematics;
  data.numdiff_lambda = lambda;
  // One column of a derivative: perturb `input` by ± its step, calc, restore.
  const auto column = [&](double& input, auto&& out) {
    const double x = input;
    const double h = ocp::central_difference_step(x);
    input = x + h;
    calc(data, k, data.numdiff_lambda);
    data.numdiff_plus = data.rate;
    input = x - h;
    calc(data, k, data.numdiff_lambda);
    input = x;
    out = (data.numdiff_plus - data.rate) / (2.0 * h);
  };
  for (int j = 0; j < 3; ++j) {
    column(k.deflection[j], data.drate_ddeflection.col(j));
    column(k.velocity[j], data.drate_dvelocity.col(j));
    column(k.acceleration[j], data.drate_dacceleration.col(j));
  }
  for (int j = 0; j < dim(); ++j) column(data.numdiff_lambda[j], data.drate_dlambda.col(j));
  // The data as calc left it at the point itself (rate and any workspace of the model's).
  calc(data, kinematics, lambda);
}

ContactModelNumDiff::ContactModelNumDiff(std::unique_ptr<ContactModel> model)
    : ContactModel(model->contact()), model_(std::move(model)) {}

std::unique_ptr<ContactModelData> ContactModelNumDiff::make_data() const {
  return model_->make_data();
}

void ContactModelNumDiff::calc(ContactModelData& data, const ContactKinematics& kinematics,
                               const Eigen::Ref<const Eigen::VectorXd>& lambda) const {
  model_->calc(data, kinematics, lambda);
}

}  // namespace ffmpc::mpc
