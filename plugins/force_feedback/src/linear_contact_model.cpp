#include "linear_contact_model.hpp"

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffmpc::formulations {
namespace {

// One value for every axis, or one per axis (x, y, z).
Result<Eigen::Vector3d> per_axis(const ConfigView& view, std::string_view key,
                                 std::vector<double> fallback) {
  auto values = view.get_doubles(key, std::move(fallback), non_negative());
  if (!values) return std::unexpected(std::move(values.error()));
  if (values->size() == 1) return Eigen::Vector3d::Constant((*values)[0]);
  if (values->size() == 3) return Eigen::Vector3d((*values)[0], (*values)[1], (*values)[2]);
  return std::unexpected(view.error(key, "needs 1 value (all axes) or 3 values (x, y, z), got " +
                                             std::to_string(values->size())));
}

class LinearContactModel final : public mpc::ContactModel {
 public:
  LinearContactModel(const ocp::ContactFrame& contact, const Eigen::Vector3d& stiffness,
                     const Eigen::Vector3d& damping)
      : ContactModel(contact), stiffness_(stiffness), damping_(damping) {}

  // Eq. 18: λ̇ = -K ṗ - B p̈ (this order rounds as the study's runs did).
  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& kinematics,
                const Eigen::Vector3d& /*lambda*/) const override {
    data.law.rate = -damping_.cwiseProduct(kinematics.acceleration) -
                    stiffness_.cwiseProduct(kinematics.velocity);
  }
  // Constant diagonal blocks (the other two keep make_data's zeros).
  void calc_law_diff(mpc::ContactModelData& data, const mpc::ContactKinematics& /*kinematics*/,
                     const Eigen::Vector3d& /*lambda*/) const override {
    data.law.drate_dvelocity = (-stiffness_).asDiagonal();
    data.law.drate_dacceleration = (-damping_).asDiagonal();
  }

 private:
  Eigen::Vector3d stiffness_;  // K, B: the diagonals, x, y, z
  Eigen::Vector3d damping_;
};

}  // namespace

Result<std::unique_ptr<mpc::ContactModel>> make_linear_contact_model(
    const mpc::ContactModelContext& context, const ConfigView& contact) {
  auto stiffness = per_axis(contact, "stiffness", {1000.0});
  if (!stiffness) return std::unexpected(std::move(stiffness.error()));
  auto damping = per_axis(contact, "damping", {100.0});
  if (!damping) return std::unexpected(std::move(damping.error()));
  return std::make_unique<LinearContactModel>(context.contact, *stiffness, *damping);
}

}  // namespace ffmpc::formulations
