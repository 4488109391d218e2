#include "linear_contact_model.hpp"

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffmpc::formulations {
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

class LinearContactModel final : public mpc::ContactModel {
 public:
  LinearContactModel(const ocp::ContactFrame& contact, Eigen::VectorXd stiffness,
                     Eigen::VectorXd damping)
      : ContactModel(contact), stiffness_(std::move(stiffness)), damping_(std::move(damping)) {}

  void calc(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
            const Eigen::Ref<const Eigen::VectorXd>& lambda) const override;
  void calc_diff(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
                 const Eigen::Ref<const Eigen::VectorXd>& lambda) const override;

 private:
  Eigen::VectorXd stiffness_;  // per axis (dim)
  Eigen::VectorXd damping_;
};

void LinearContactModel::calc(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
                              const Eigen::Ref<const Eigen::VectorXd>& /*lambda*/) const {
  // Eq. 18: λ̇ = -K ṗ - B p̈ on each force axis.
  for (int i = 0; i < dim(); ++i) {
    const int a = contact().axes[static_cast<std::size_t>(i)];
    data.rate[i] =
        -stiffness_[i] * kinematics.velocity[a] - damping_[i] * kinematics.acceleration[a];
  }
}

void LinearContactModel::calc_diff(mpc::ContactModelData& data,
                                   const mpc::ContactKinematics& /*kinematics*/,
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

}  // namespace

Result<std::unique_ptr<mpc::ContactModel>> make_linear_contact_model(
    const mpc::ContactModelContext& context, const ConfigView& contact) {
  auto stiffness = per_axis(contact, "stiffness", {1000.0}, context.contact);
  if (!stiffness) return std::unexpected(std::move(stiffness.error()));
  auto damping = per_axis(contact, "damping", {100.0}, context.contact);
  if (!damping) return std::unexpected(std::move(damping.error()));
  return std::make_unique<LinearContactModel>(context.contact, std::move(*stiffness),
                                              std::move(*damping));
}

}  // namespace ffmpc::formulations
