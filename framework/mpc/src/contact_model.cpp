#include "ffmpc/mpc/contact_model.hpp"

#include <string>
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
      drate_dlambda(Eigen::MatrixXd::Zero(dim, dim)) {}

ContactModel::ContactModel(const ocp::ContactFrame& contact) : contact_(contact) {}

std::unique_ptr<ContactModelData> ContactModel::make_data() const {
  return std::make_unique<ContactModelData>(dim());
}

void ContactModel::calc(ContactModelData& data, const ContactKinematics& kinematics,
                        const Eigen::Ref<const Eigen::VectorXd>& lambda) const {
  const auto& axes = contact_.axes;
  data.lambda.setZero();
  for (int i = 0; i < dim(); ++i) data.lambda[axes[static_cast<std::size_t>(i)]] = lambda[i];
  calc_law(data, kinematics, data.lambda);
  for (int i = 0; i < dim(); ++i) data.rate[i] = data.law.rate[axes[static_cast<std::size_t>(i)]];
}

void ContactModel::calc_diff(ContactModelData& data, const ContactKinematics& kinematics,
                             const Eigen::Ref<const Eigen::VectorXd>& /*lambda*/) const {
  // data.lambda: the three-axis force calc formed at the same arguments.
  calc_law_diff(data, kinematics, data.lambda);
  const auto& axes = contact_.axes;
  const ContactLaw& law = data.law;
  for (int i = 0; i < dim(); ++i) {
    const auto a = static_cast<Eigen::Index>(axes[static_cast<std::size_t>(i)]);
    data.drate_ddeflection.row(i) = law.drate_ddeflection.row(a);
    data.drate_dvelocity.row(i) = law.drate_dvelocity.row(a);
    data.drate_dacceleration.row(i) = law.drate_dacceleration.row(a);
    for (int j = 0; j < dim(); ++j) {
      data.drate_dlambda(i, j) = law.drate_dlambda(a, axes[static_cast<std::size_t>(j)]);
    }
  }
}

std::string ContactModel::differentiated_name() const {
  return type_name(typeid(*this));
}

void ContactModel::calc_law_diff(ContactModelData& data, const ContactKinematics& kinematics,
                                 const Eigen::Vector3d& lambda) const {
  std::call_once(numerical_notice_, [this] {
    log_info(
        "contact model {} is differentiated numerically: central differences of its calc, {} "
        "calls per calc_diff",
        differentiated_name(), 2 * (9 + dim()) + 1);
  });
  ContactKinematics k = kinematics;
  Eigen::Vector3d l = lambda;
  ContactLaw& law = data.law;
  // One column of a derivative: perturb `input` by ± its step, calc_law, restore.
  const auto column = [&](double& input, auto&& out) {
    const double x = input;
    const double h = ocp::central_difference_step(x);
    input = x + h;
    calc_law(data, k, l);
    data.numdiff_plus = law.rate;
    input = x - h;
    calc_law(data, k, l);
    input = x;
    out = (data.numdiff_plus - law.rate) / (2.0 * h);
  };
  for (int j = 0; j < 3; ++j) {
    column(k.deflection[j], law.drate_ddeflection.col(j));
    column(k.velocity[j], law.drate_dvelocity.col(j));
    column(k.acceleration[j], law.drate_dacceleration.col(j));
  }
  // λ only along the configured axes (the others are 0 and never read).
  for (int j = 0; j < dim(); ++j) {
    const int a = contact_.axes[static_cast<std::size_t>(j)];
    column(l[a], law.drate_dlambda.col(a));
  }
  // The data as calc_law left it at the point itself (rate and any workspace of the model's).
  calc_law(data, kinematics, lambda);
}

ContactModelNumDiff::ContactModelNumDiff(std::unique_ptr<ContactModel> model)
    : ContactModel(model->contact()), model_(std::move(model)) {}

std::unique_ptr<ContactModelData> ContactModelNumDiff::make_data() const {
  return model_->make_data();
}

void ContactModelNumDiff::calc_law(ContactModelData& data, const ContactKinematics& kinematics,
                                   const Eigen::Vector3d& lambda) const {
  model_->calc_law(data, kinematics, lambda);
}

}  // namespace ffmpc::mpc
