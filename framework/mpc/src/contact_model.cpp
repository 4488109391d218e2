#include "ffmpc/mpc/contact_model.hpp"

#include <cassert>
#include <string>
#include <utility>
#include <vector>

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

LinearContactModel::LinearContactModel(const ocp::ContactFrame& contact,
                                       const Eigen::VectorXd& stiffness,
                                       const Eigen::VectorXd& damping)
    : ContactModel(contact), stiffness_(stiffness), damping_(damping) {
  assert(stiffness_.size() == dim() && damping_.size() == dim());
}

namespace {

// One value for every axis, or one per axis of the contact.
Result<Eigen::VectorXd> per_axis(const ConfigView& view, std::string_view key,
                                 std::vector<double> fallback, const ocp::ContactFrame& contact) {
  auto values = view.get_doubles(key, std::move(fallback), non_negative());
  if (!values) return std::unexpected(std::move(values.error()));
  const auto n = static_cast<int>(values->size());
  Eigen::VectorXd result(contact.naxes);
  if (n == 1) {
    result.setConstant((*values)[0]);
  } else if (n == 3) {
    // Given in x, y, z: take the contact's axes.
    for (int i = 0; i < contact.naxes; ++i) {
      result[i] = (*values)[static_cast<std::size_t>(contact.axes[static_cast<std::size_t>(i)])];
    }
  } else {
    return std::unexpected(view.error(
        key, "needs 1 value (all axes) or 3 values (x, y, z), got " + std::to_string(n)));
  }
  return result;
}

}  // namespace

Result<std::unique_ptr<ContactModel>> LinearContactModel::create(const ContactModelContext& context,
                                                                 const ConfigView& contact) {
  auto stiffness = per_axis(contact, "stiffness", {1000.0}, context.contact);
  if (!stiffness) return std::unexpected(std::move(stiffness.error()));
  auto damping = per_axis(contact, "damping", {100.0}, context.contact);
  if (!damping) return std::unexpected(std::move(damping.error()));
  return std::make_unique<LinearContactModel>(context.contact, *stiffness, *damping);
}

void LinearContactModel::calc(ContactModelData& data, const ContactKinematics& kinematics,
                              const Eigen::Ref<const Eigen::VectorXd>& /*lambda*/) const {
  // Eq. 18: λ̇ = -K ṗ - B p̈ on each force axis.
  for (int i = 0; i < dim(); ++i) {
    const int a = contact().axes[static_cast<std::size_t>(i)];
    data.rate[i] =
        -stiffness_[i] * kinematics.velocity[a] - damping_[i] * kinematics.acceleration[a];
  }
}

void LinearContactModel::calc_diff(ContactModelData& data, const ContactKinematics& /*kinematics*/,
                                   const Eigen::Ref<const Eigen::VectorXd>& /*lambda*/) const {
  data.drate_ddeflection.setZero();
  data.drate_dvelocity.setZero();
  data.drate_dacceleration.setZero();
  data.drate_dlambda.setZero();
  for (int i = 0; i < dim(); ++i) {
    const int a = contact().axes[static_cast<std::size_t>(i)];
    data.drate_dvelocity(i, a) = -stiffness_[i];
    data.drate_dacceleration(i, a) = -damping_[i];
  }
}

}  // namespace ffmpc::mpc
