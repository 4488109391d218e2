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
  void calc(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics& kin,
            const Eigen::Ref<const Eigen::VectorXd>&) const override {
    for (int i = 0; i < dim(); ++i) data.rate[i] = -k_ * kin.velocity[axis(i)];
  }
  void calc_diff(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics&,
                 const Eigen::Ref<const Eigen::VectorXd>&) const override {
    data.drate_ddeflection.setZero();
    data.drate_dvelocity.setZero();
    data.drate_dacceleration.setZero();
    data.drate_dlambda.setZero();
    for (int i = 0; i < dim(); ++i) {
      data.drate_dvelocity(i, axis(i)) = -k_;
      data.drate_dvelocity(i, (axis(i) + 1) % 3) = 1.0;
    }
  }

 private:
  [[nodiscard]] int axis(int i) const { return contact().axes[static_cast<std::size_t>(i)]; }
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
