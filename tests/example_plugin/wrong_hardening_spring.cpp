// examples/hardening_spring with analytic derivatives, one of them wrong: ∂λ̇/∂Δp lacks the 2 of
// d(Δp²)/dΔp. `ffmpc check --derivatives` must name that block and pass the others.
#include <memory>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace {

using namespace ffmpc;

struct Parameters {
  Eigen::Matrix<double, 1, 1> stiffness{1e3}, damping{1e2};
  double hardening = 0.01;
  static void declare(Declaration<Parameters>& d) {
    d.key("stiffness", &Parameters::stiffness).bounds(non_negative()).unit("N/m").doc("K");
    d.key("damping", &Parameters::damping).bounds(non_negative()).unit("N s/m").doc("B");
    d.key("hardening", &Parameters::hardening).bounds(positive()).unit("m").doc("d: 2K at d");
  }
};

class WrongHardeningSpring final : public mpc::ContactModel {
 public:
  WrongHardeningSpring(const mpc::ContactModelContext& c, const Parameters& p)
      : ContactModel(c.contact), k_(p.stiffness[0]), b_(p.damping[0]), d_(p.hardening) {}
  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& kin,
                const Eigen::Vector3d&) const override {
    const Eigen::Array3d k = k_ * (1.0 + kin.deflection.array().square() / (d_ * d_));
    data.law.rate = -(k * kin.velocity.array()).matrix() - b_ * kin.acceleration;
  }
  void calc_law_diff(mpc::ContactModelData& data, const mpc::ContactKinematics& kin,
                     const Eigen::Vector3d&) const override {
    const Eigen::Array3d dp = kin.deflection.array(), v = kin.velocity.array();
    data.law.drate_ddeflection = (-k_ * dp * v / (d_ * d_)).matrix().asDiagonal();  // 2 missing
    data.law.drate_dvelocity = (-k_ * (1.0 + dp.square() / (d_ * d_))).matrix().asDiagonal();
    data.law.drate_dacceleration = -b_ * Eigen::Matrix3d::Identity();
  }

 private:
  double k_, b_, d_;
};

Result<std::unique_ptr<mpc::ContactModel>> make(const mpc::ContactModelContext& context,
                                                const ConfigView& contact) {
  return std::make_unique<WrongHardeningSpring>(context, FFMPC_TRY(parse<Parameters>(contact)));
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::ContactModel>("wrong_hardening_spring", make, keys<Parameters>());
}

}  // namespace

FFMPC_PLUGIN("1.0.0", register_factories)
