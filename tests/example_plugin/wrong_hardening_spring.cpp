// examples/hardening_spring with analytic derivatives, one of them wrong: ∂λ̇/∂Δp lacks the 2 of
// d(Δp²)/dΔp. `ffmpc check --derivatives` must name that block and pass the others.
#include <memory>
#include <utility>
#include <vector>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace {

using namespace ffmpc;

class WrongHardeningSpring final : public mpc::ContactModel {
 public:
  WrongHardeningSpring(const mpc::ContactModelContext& c, double k, double b, double d)
      : ContactModel(c.contact), k_(k), b_(b), d_(d) {}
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

Result<double> one(const ConfigView& contact, std::string_view key) {
  auto v = contact.get_doubles(key, non_negative());
  if (v && v->size() == 1) return (*v)[0];
  return std::unexpected(v ? contact.error(key, "needs 1 value") : v.error());
}

Result<std::unique_ptr<mpc::ContactModel>> make(const mpc::ContactModelContext& context,
                                                const ConfigView& contact) {
  auto k = one(contact, "stiffness"), b = one(contact, "damping");
  auto d = contact.get_double("hardening", 0.01, positive());
  if (!k || !b || !d) return std::unexpected(!k ? k.error() : !b ? b.error() : d.error());
  return std::make_unique<WrongHardeningSpring>(context, *k, *b, *d);
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::ContactModel>("wrong_hardening_spring", make);
}

}  // namespace

FFMPC_PLUGIN("1.0.0", register_factories)
