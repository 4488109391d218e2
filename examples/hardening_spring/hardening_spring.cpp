// Kelvin-Voigt with a hardening spring, its law only (differentiated numerically by ffmpc): per
// axis λ = -K (Δp + Δp³/(3d²)) - Bṗ, λ̇ = -K (1 + Δp²/d²) ṗ - Bp̈ (eq. 16-18 as d → ∞). Keys:
// stiffness = [K] (N/m), damping = [B] (N·s/m), hardening = d (m, default 0.01).
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"
namespace hardening_spring {
using namespace ffmpc;

class HardeningSpring final : public mpc::ContactModel {
  double k_, b_, d_;

 public:
  HardeningSpring(const mpc::ContactModelContext& c, double k, double b, double d)
      : ContactModel(c.contact), k_(k), b_(b), d_(d) {}
  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& kin,
                const Eigen::Vector3d& /*lambda*/) const override {
    const Eigen::Array3d k = k_ * (1.0 + kin.deflection.array().square() / (d_ * d_));
    data.law.rate = -(k * kin.velocity.array()).matrix() - b_ * kin.acceleration;
  }
};

Result<double> one(const ConfigView& contact, std::string_view key) {  // `key = [value]`
  auto v = contact.get_doubles(key, non_negative());
  if (v && v->size() == 1) return (*v)[0];
  return std::unexpected(v ? contact.error(key, "needs 1 value") : v.error());
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::ContactModel>(
      "hardening_spring",
      [](const auto& context, const auto& contact) -> Result<std::unique_ptr<mpc::ContactModel>> {
        auto k = one(contact, "stiffness"), b = one(contact, "damping");
        auto d = contact.get_double("hardening", 0.01, positive());
        if (!k || !b || !d) return std::unexpected(!k ? k.error() : !b ? b.error() : d.error());
        return std::make_unique<HardeningSpring>(context, *k, *b, *d);
      });
}
}  // namespace hardening_spring
FFMPC_PLUGIN("1.0.0", hardening_spring::register_factories)
