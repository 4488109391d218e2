// The Hunt-Crossley contact model as a plugin: along the contact normal n̂ (world axes), the
// penetration δ = max(0, -n̂ᵀ(p - p_c)) and the force λ = (K δⁿ + B δⁿ δ̇) n̂, which pushes the
// robot out of the surface. max(0, ·) is smoothed by s(δ) = (δ + √(δ² + ε²)) / 2 so that the
// force rate has derivatives everywhere; the force uses s and its rate ṡ = s'(δ) δ̇:
//   f = sⁿ (K + B ṡ),   ḟ = n sⁿ⁻¹ ṡ (K + B ṡ) + B sⁿ s̈,   s̈ = s''(δ) δ̇² + s'(δ) δ̈,
// with δ̇ = -n̂ᵀṗ and δ̈ = -n̂ᵀp̈, and λ̇ = ḟ n̂ in the three axes (the framework keeps the
// contact's). λ̇ does not depend on λ.
// Keys of [controller.contact]: stiffness = [K] (N/mⁿ), damping = [B] (N·s/mⁿ⁺¹), exponent n
// (>= 1, default 1.5), normal (default [0, 0, 1], normalised), smoothing ε (m, > 0, default 1e-4).
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace hunt_crossley {
namespace {

using ffmpc::ConfigView;
using ffmpc::Result;
using ffmpc::mpc::ContactKinematics;
using ffmpc::mpc::ContactModel;
using ffmpc::mpc::ContactModelData;

struct Parameters {
  double stiffness = 0.0;
  double damping = 0.0;
  double exponent = 1.5;
  double smoothing = 1e-4;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

class HuntCrossley final : public ContactModel {
 public:
  HuntCrossley(const ffmpc::ocp::ContactFrame& contact, const Parameters& p)
      : ContactModel(contact), p_(p) {}

  void calc_law(ContactModelData& data, const ContactKinematics& k,
                const Eigen::Vector3d& /*lambda*/) const override {
    data.law.rate = terms(k).fdot * p_.normal;
  }

  void calc_law_diff(ContactModelData& data, const ContactKinematics& k,
                     const Eigen::Vector3d& /*lambda*/) const override {
    const Terms t = terms(k);
    const double n = p_.exponent, K = p_.stiffness, B = p_.damping;
    const double sn = std::pow(t.s, n), sn1 = std::pow(t.s, n - 1.0), sn2 = std::pow(t.s, n - 2.0);
    // ∂ḟ/∂δ, ∂ḟ/∂δ̇, ∂ḟ/∂δ̈ (see the header comment for ḟ).
    const double dfdot_ddelta = n * (n - 1.0) * sn2 * t.s1 * t.sdot * (K + B * t.sdot) +
                                n * sn1 * (t.s2 * t.delta_dot) * (K + 2.0 * B * t.sdot) +
                                B * n * sn1 * t.s1 * t.sddot +
                                B * sn * (t.s3 * t.delta_dot * t.delta_dot + t.s2 * t.delta_ddot);
    const double dfdot_ddelta_dot =
        n * sn1 * t.s1 * (K + 2.0 * B * t.sdot) + 2.0 * B * sn * t.s2 * t.delta_dot;
    const double dfdot_ddelta_ddot = B * sn * t.s1;
    // δ, δ̇, δ̈ are -n̂ᵀ of Δp, ṗ, p̈.
    const Eigen::Matrix3d nn = p_.normal * p_.normal.transpose();
    data.law.drate_ddeflection = -dfdot_ddelta * nn;
    data.law.drate_dvelocity = -dfdot_ddelta_dot * nn;
    data.law.drate_dacceleration = -dfdot_ddelta_ddot * nn;
  }

 private:
  struct Terms {
    double delta, delta_dot, delta_ddot;  // penetration and its time derivatives
    double s, s1, s2, s3;                 // smoothed penetration and its δ-derivatives
    double sdot, sddot;                   // ṡ, s̈
    double fdot;
  };

  [[nodiscard]] Terms terms(const ContactKinematics& k) const {
    Terms t{};
    t.delta = -p_.normal.dot(k.deflection);
    t.delta_dot = -p_.normal.dot(k.velocity);
    t.delta_ddot = -p_.normal.dot(k.acceleration);
    const double e2 = p_.smoothing * p_.smoothing;
    const double r = std::sqrt(t.delta * t.delta + e2);
    t.s = 0.5 * (t.delta + r);
    t.s1 = 0.5 * (1.0 + t.delta / r);
    t.s2 = 0.5 * e2 / (r * r * r);
    t.s3 = -1.5 * e2 * t.delta / (r * r * r * r * r);
    t.sdot = t.s1 * t.delta_dot;
    t.sddot = t.s2 * t.delta_dot * t.delta_dot + t.s1 * t.delta_ddot;
    const double n = p_.exponent;
    t.fdot = n * std::pow(t.s, n - 1.0) * t.sdot * (p_.stiffness + p_.damping * t.sdot) +
             p_.damping * std::pow(t.s, n) * t.sddot;
    return t;
  }

  Parameters p_;
};

Result<double> single(const ConfigView& view, std::string_view key, double fallback) {
  auto values = view.get_doubles(key, std::vector<double>{fallback}, ffmpc::non_negative());
  if (!values) return std::unexpected(std::move(values.error()));
  if (values->size() != 1) {
    return std::unexpected(view.error(key, "needs 1 value along the normal (hunt_crossley)"));
  }
  return (*values)[0];
}

Result<std::unique_ptr<ContactModel>> make_hunt_crossley(
    const ffmpc::mpc::ContactModelContext& context, const ConfigView& contact) {
  Parameters p;
  auto K = single(contact, "stiffness", 1e4);
  if (!K) return std::unexpected(std::move(K.error()));
  auto B = single(contact, "damping", 1e2);
  if (!B) return std::unexpected(std::move(B.error()));
  auto n = contact.get_double("exponent", 1.5, ffmpc::at_least(1.0));
  if (!n) return std::unexpected(std::move(n.error()));
  auto eps = contact.get_double("smoothing", 1e-4, ffmpc::positive());
  if (!eps) return std::unexpected(std::move(eps.error()));
  auto normal = contact.get_doubles("normal", std::vector<double>{0.0, 0.0, 1.0});
  if (!normal) return std::unexpected(std::move(normal.error()));
  if (normal->size() != 3) return std::unexpected(contact.error("normal", "needs 3 values"));
  p.normal = Eigen::Vector3d((*normal)[0], (*normal)[1], (*normal)[2]);
  if (p.normal.norm() < 1e-9) return std::unexpected(contact.error("normal", "must not be zero"));
  p.normal.normalize();
  p.stiffness = *K;
  p.damping = *B;
  p.exponent = *n;
  p.smoothing = *eps;
  return std::make_unique<HuntCrossley>(context.contact, p);
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ContactModel>("hunt_crossley", make_hunt_crossley);
}

}  // namespace
}  // namespace hunt_crossley

FFMPC_PLUGIN("1.0.0", hunt_crossley::register_factories)
