// The Hunt-Crossley contact model as a plugin: along the normal n̂ (world axes), penetration
// δ = max(0, -n̂ᵀ(p - p_c)) and force λ = (K δⁿ + B δⁿ δ̇) n̂, away from the surface. max(0, ·) is
// smoothed by s(δ) = (δ + √(δ² + ε²)) / 2 so that the force rate is smooth, with ṡ = s'(δ) δ̇:
//   f = sⁿ (K + B ṡ),   ḟ = n sⁿ⁻¹ ṡ (K + B ṡ) + B sⁿ s̈,   s̈ = s''(δ) δ̇² + s'(δ) δ̈,
// δ̇ = -n̂ᵀṗ, δ̈ = -n̂ᵀp̈ and λ̇ = ḟ n̂ in the three axes; λ̇ does not depend on λ.
#include <cmath>
#include <memory>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace hunt_crossley {
namespace {

namespace mpc = ffmpc::mpc;

// The keys of [controller.contact]; K and B are one-value arrays, as the linear model's per axis.
struct Parameters {
  Eigen::Matrix<double, 1, 1> stiffness{1e4}, damping{1e2};
  double exponent = 1.5, smoothing = 1e-4;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  static void declare(ffmpc::Declaration<Parameters>& d) {
    d.key("stiffness", &Parameters::stiffness).bounds(ffmpc::non_negative()).unit("N/m^n").doc("K");
    d.key("damping", &Parameters::damping).bounds(ffmpc::non_negative()).unit("N s/m^(n+1)");
    d.key("exponent", &Parameters::exponent).bounds(ffmpc::at_least(1.0)).doc("n");
    d.key("smoothing", &Parameters::smoothing).bounds(ffmpc::positive()).unit("m").doc("ε of s");
    d.key("normal", &Parameters::normal).normalized().doc("n̂, world axes");
  }
};

class HuntCrossley final : public mpc::ContactModel {
 public:
  HuntCrossley(const ffmpc::ocp::ContactFrame& contact, const Parameters& p)
      : ContactModel(contact), p_(p) {}
  void calc_law(mpc::ContactModelData& data, const mpc::ContactKinematics& k,
                const Eigen::Vector3d& /*lambda*/) const override {
    data.law.rate = law(k, nullptr) * p_.normal;
  }
  void calc_law_diff(mpc::ContactModelData& data, const mpc::ContactKinematics& k,
                     const Eigen::Vector3d& /*lambda*/) const override {
    Eigen::Vector3d d;  // ∂ḟ/∂(δ, δ̇, δ̈), which are -n̂ᵀ of (Δp, ṗ, p̈)
    law(k, &d);
    const Eigen::Matrix3d nn = p_.normal * p_.normal.transpose();
    data.law.drate_ddeflection = -d[0] * nn;
    data.law.drate_dvelocity = -d[1] * nn;
    data.law.drate_dacceleration = -d[2] * nn;
  }

 private:
  // ḟ (header comment), and its derivatives by δ, δ̇, δ̈ into `d` when given.
  double law(const mpc::ContactKinematics& k, Eigen::Vector3d* d) const {
    const double dl = -p_.normal.dot(k.deflection), dd = -p_.normal.dot(k.velocity);
    const double ddd = -p_.normal.dot(k.acceleration);
    const double e2 = p_.smoothing * p_.smoothing, r = std::sqrt(dl * dl + e2);
    const double s = 0.5 * (dl + r), s1 = 0.5 * (1.0 + dl / r), s2 = 0.5 * e2 / (r * r * r);
    const double sdot = s1 * dd, sddot = s2 * dd * dd + s1 * ddd;
    const double n = p_.exponent, K = p_.stiffness(0), B = p_.damping(0);
    const double sn = std::pow(s, n), sn1 = std::pow(s, n - 1.0);
    if (d != nullptr) {
      const double s3 = -1.5 * e2 * dl / (r * r * r * r * r), sn2 = std::pow(s, n - 2.0);
      (*d)[0] = n * (n - 1.0) * sn2 * s1 * sdot * (K + B * sdot) +
                n * sn1 * (s2 * dd) * (K + 2.0 * B * sdot) + B * n * sn1 * s1 * sddot +
                B * sn * (s3 * dd * dd + s2 * ddd);
      (*d)[1] = n * sn1 * s1 * (K + 2.0 * B * sdot) + 2.0 * B * sn * s2 * dd;
      (*d)[2] = B * sn * s1;
    }
    return n * sn1 * sdot * (K + B * sdot) + B * sn * sddot;
  }
  Parameters p_;
};

ffmpc::Result<std::unique_ptr<mpc::ContactModel>> make(const mpc::ContactModelContext& context,
                                                       const ffmpc::ConfigView& contact) {
  return std::make_unique<HuntCrossley>(context.contact,
                                        FFMPC_TRY(ffmpc::parse<Parameters>(contact)));
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<mpc::ContactModel>("hunt_crossley", make, ffmpc::keys<Parameters>());
}

}  // namespace
}  // namespace hunt_crossley

FFMPC_PLUGIN("1.0.0", hunt_crossley::register_factories)
