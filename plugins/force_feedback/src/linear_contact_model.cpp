#include "linear_contact_model.hpp"

#include "ffmpc/core/parameters.hpp"

namespace ffmpc::formulations {
namespace {

// The keys of [controller.contact] it reads (the formulation reads the others).
struct Parameters {
  Eigen::Vector3d stiffness = Eigen::Vector3d::Constant(1000.0);
  Eigen::Vector3d damping = Eigen::Vector3d::Constant(100.0);
  static void declare(Declaration<Parameters>& d) {
    d.key("stiffness", &Parameters::stiffness)
        .broadcast()
        .bounds(non_negative())
        .unit("N/m")
        .doc("K of eq. 18, one value for every axis or one per axis (x, y, z)");
    d.key("damping", &Parameters::damping)
        .broadcast()
        .bounds(non_negative())
        .unit("N s/m")
        .doc("B of eq. 18, one value for every axis or one per axis (x, y, z)");
  }
};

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
  const Parameters p = FFMPC_TRY(parse<Parameters>(contact));
  return std::make_unique<LinearContactModel>(context.contact, p.stiffness, p.damping);
}

KeyList linear_contact_model_keys() {
  return keys<Parameters>();
}

}  // namespace ffmpc::formulations
