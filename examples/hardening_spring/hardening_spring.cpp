// Kelvin-Voigt with a hardening spring, its law only (differentiated numerically by ffmpc): per
// axis λ = -K (Δp + Δp³/(3d²)) - Bṗ, λ̇ = -K (1 + Δp²/d²) ṗ - Bp̈ (eq. 16-18 as d → ∞).
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"
namespace hardening_spring {
using namespace ffmpc;
struct Parameters {  // of [controller.contact]; K and B one-value arrays, as the linear model's
  Eigen::Matrix<double, 1, 1> stiffness{1e3}, damping{1e2};
  double hardening = 0.01;
  static void declare(Declaration<Parameters>& d) {
    d.key("stiffness", &Parameters::stiffness).bounds(non_negative()).unit("N/m").doc("K");
    d.key("damping", &Parameters::damping).bounds(non_negative()).unit("N s/m").doc("B");
    d.key("hardening", &Parameters::hardening).bounds(positive()).unit("m").doc("d: 2K at d");
  }
};

struct HardeningSpring final : mpc::ContactModel {
  HardeningSpring(const mpc::ContactModelContext& c, const Parameters& p)
      : ContactModel(c.contact), p(p) {}
  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& kin,
                const Eigen::Vector3d& /*lambda*/) const override {
    const double d2 = p.hardening * p.hardening;
    const Eigen::Array3d k = p.stiffness[0] * (1.0 + kin.deflection.array().square() / d2);
    data.law.rate = -(k * kin.velocity.array()).matrix() - p.damping[0] * kin.acceleration;
  }
  Parameters p;
};

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::ContactModel>(
      "hardening_spring",
      [](const auto& context, const auto& contact) -> Result<std::unique_ptr<mpc::ContactModel>> {
        return std::make_unique<HardeningSpring>(context, FFMPC_TRY(parse<Parameters>(contact)));
      },
      keys<Parameters>());
}
}  // namespace hardening_spring
FFMPC_PLUGIN("1.0.0", hardening_spring::register_factories)
