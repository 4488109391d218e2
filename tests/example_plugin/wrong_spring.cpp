// contact_model.hpp's Spring (λ̇ = -k ṗ) with analytic derivatives, one of them wrong: ∂λ̇/∂ṗ
// has -k on the force axis and a spurious 1 beside it.
#include <memory>
#include <utility>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace {

class WrongSpring final : public ffmpc::mpc::ContactModel {
 public:
  WrongSpring(const ffmpc::mpc::ContactModelContext& c, double k)
      : ContactModel(c.contact), k_(k) {}
  void calc_law(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics& kin,
                const Eigen::Vector3d&) const override {
    data.law.rate = -k_ * kin.velocity;
  }
  void calc_law_diff(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics&,
                     const Eigen::Vector3d&) const override {
    data.law.drate_dvelocity = -k_ * Eigen::Matrix3d::Identity();
    for (int a = 0; a < 3; ++a) data.law.drate_dvelocity(a, (a + 1) % 3) = 1.0;
  }

 private:
  double k_;
};

ffmpc::Result<std::unique_ptr<ffmpc::mpc::ContactModel>> make_wrong_spring(
    const ffmpc::mpc::ContactModelContext& context, const ffmpc::ConfigView& contact) {
  auto k = contact.get_double("gain", 1000.0, ffmpc::non_negative());
  if (!k) return std::unexpected(std::move(k.error()));
  return std::make_unique<WrongSpring>(context, *k);
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::mpc::ContactModel>("wrong_spring", make_wrong_spring);
}

}  // namespace

FFMPC_PLUGIN("1.0.0", register_factories)
