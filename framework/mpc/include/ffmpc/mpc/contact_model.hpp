#pragma once
// ContactModel: the soft contact force dynamics λ̇ = g(Δp, ṗ, p̈, λ) of the force-feedback MPC
// (section V). The force_feedback formulation owns one, chosen by name from the config
// (`[controller.contact] model = "linear"`, or the name a plugin registered), and chains its
// partial derivatives through the kinematic derivatives of the contact point (eq. 23).
//
// Conventions:
// - Everything is in LOCAL_WORLD_ALIGNED axes at the contact frame (world axes at the contact
//   point): Δp = p(q) - p_c (p_c the node's anchor, ContactMode::anchor), ṗ = J(q) q̇, and p̈ the
//   classical linear acceleration of the contact point (J q̈ + J̇ q̇ + ω × ṗ).
// - A model writes its law in the three axes: calc_law sets data.law.rate = λ̇(Δp, ṗ, p̈, λ), all
//   3-vectors, λ the force the environment applies on the robot (positive along +z when the robot
//   presses down on a table) with 0 on the axes the contact does not have; calc_law_diff (after
//   calc_law, same arguments) sets the four 3 x 3 partial derivatives in data.law. Both run in the
//   solver's hot loop: no allocation (workspaces come from make_data), no failure.
// - The framework selects the configured axes (`axes()`, 1D: {2}, the normal z; 3D: {0, 1, 2}):
//   calc and calc_diff give λ̇ and its derivatives on them (data.rate, data.drate_*, dim() rows),
//   what the force_feedback formulation reads.
// - calc_law_diff is optional: a model that implements only calc_law is differentiated
//   numerically (the default: central differences of calc_law over the 9 + dim inputs, the step
//   chosen per entry; 2 (9 + dim) + 1 calls), and the log says so once. `ffmpc check
//   --derivatives` checks an analytic calc_law_diff against the same differences.
//
// How to write one (complete out-of-tree plugins: examples/hardening_spring, its law only, and
// examples/hunt_crossley, with analytic derivatives; docs/tutorials/contact_model.md; a test
// compiles and checks this snippet, the lines between its markers):
// clang-format off
// contact-model-snippet-begin
//   #include "ffmpc/core/parameters.hpp"
//   #include "ffmpc/mpc/contact_model.hpp"
//   #include "ffmpc/plugin/abi.hpp"
//
//   // The keys of [controller.contact] this model reads, declared once: parsed, checked and
//   // listed by `ffmpc config-reference`.
//   struct SpringParameters {
//     double gain = 1000.0;
//     static void declare(ffmpc::Declaration<SpringParameters>& d) {
//       d.key("gain", &SpringParameters::gain).bounds(ffmpc::non_negative()).unit("N/m")
//           .doc("k of the rate law");
//     }
//   };
//
//   // λ̇ = -k ṗ, in the three axes (the framework keeps the configured ones).
//   class Spring final : public ffmpc::mpc::ContactModel {
//    public:
//     Spring(const ffmpc::mpc::ContactModelContext& c, double k) : ContactModel(c.contact), k_(k) {}
//     void calc_law(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics& kin,
//                   const Eigen::Vector3d& /*lambda*/) const override {
//       data.law.rate = -k_ * kin.velocity;
//     }
//     // Optional: calc_law_diff, the analytic derivatives (default: numerical).
//
//    private:
//     double k_;
//   };
//
//   ffmpc::Result<std::unique_ptr<ffmpc::mpc::ContactModel>> make_spring(
//       const ffmpc::mpc::ContactModelContext& context, const ffmpc::ConfigView& contact) {
//     const SpringParameters p = FFMPC_TRY(ffmpc::parse<SpringParameters>(contact));
//     return std::make_unique<Spring>(context, p.gain);
//   }
//
//   void register_factories(ffmpc::plugin::Registry& registry) {
//     registry.add<ffmpc::mpc::ContactModel>("spring", make_spring,
//                                            ffmpc::keys<SpringParameters>());
//   }
//   FFMPC_PLUGIN("1.0.0", register_factories)
// contact-model-snippet-end
// clang-format on
// The factory reads its own keys of `[controller.contact]` (every other key of that table is the
// formulation's); parse<P> names a bad value's key and position.
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/signals.hpp"

namespace ffmpc::mpc {

// The contact kinematics a model sees, world-aligned (see the header comment).
struct ContactKinematics {
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();    // Δp = p - p_c
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // ṗ
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // p̈ (classical)
};

// What a contact model's factory gets besides its config table.
struct ContactModelContext {
  ocp::ContactFrame contact;  // frame and force axes (contact.naxes = dim of λ, 1 or 3)
};

// A model's law in the contact frame's three axes (header comment).
struct ContactLaw {
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();                 // λ̇
  Eigen::Matrix3d drate_ddeflection = Eigen::Matrix3d::Zero();    // ∂λ̇/∂Δp
  Eigen::Matrix3d drate_dvelocity = Eigen::Matrix3d::Zero();      // ∂λ̇/∂ṗ
  Eigen::Matrix3d drate_dacceleration = Eigen::Matrix3d::Zero();  // ∂λ̇/∂p̈
  Eigen::Matrix3d drate_dlambda = Eigen::Matrix3d::Zero();        // ∂λ̇/∂λ
};

struct ContactModelData {
  explicit ContactModelData(int dim);
  virtual ~ContactModelData() = default;
  ContactModelData(const ContactModelData&) = delete;
  ContactModelData& operator=(const ContactModelData&) = delete;

  ContactLaw law;  // what calc_law and calc_law_diff write
  // The law on the configured axes (calc, calc_diff):
  Eigen::VectorXd rate;                              // λ̇ (dim)
  Eigen::MatrixXd drate_ddeflection;                 // ∂λ̇/∂Δp (dim x 3)
  Eigen::MatrixXd drate_dvelocity;                   // ∂λ̇/∂ṗ (dim x 3)
  Eigen::MatrixXd drate_dacceleration;               // ∂λ̇/∂p̈ (dim x 3)
  Eigen::MatrixXd drate_dlambda;                     // ∂λ̇/∂λ (dim x dim)
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  // λ in the three axes, as calc_law gets it
  Eigen::Vector3d numdiff_plus = Eigen::Vector3d::Zero();  // workspace of the numerical law
};

class ContactModel {
 public:
  static constexpr std::string_view plugin_kind = "contact_model";
  static constexpr std::string_view config_table = "controller.contact";
  // `contact` is the config's [controller.contact] table.
  using Factory = std::function<Result<std::unique_ptr<ContactModel>>(
      const ContactModelContext& context, const ConfigView& contact)>;

  explicit ContactModel(const ocp::ContactFrame& contact);
  virtual ~ContactModel() = default;

  [[nodiscard]] int dim() const { return contact_.naxes; }
  [[nodiscard]] const ocp::ContactFrame& contact() const { return contact_; }

  // The default allocates a ContactModelData of dim(); override to add workspaces.
  [[nodiscard]] virtual std::unique_ptr<ContactModelData> make_data() const;
  // The law, what a model implements: data.law.rate = λ̇ in the three axes.
  virtual void calc_law(ContactModelData& data, const ContactKinematics& kinematics,
                        const Eigen::Vector3d& lambda) const = 0;
  // data.law.drate_* (after calc_law at the same arguments). The default differentiates
  // calc_law numerically (header comment) and leaves data as calc_law left it.
  virtual void calc_law_diff(ContactModelData& data, const ContactKinematics& kinematics,
                             const Eigen::Vector3d& lambda) const;

  // The law on the configured axes, `lambda` of size dim(): data.rate.
  void calc(ContactModelData& data, const ContactKinematics& kinematics,
            const Eigen::Ref<const Eigen::VectorXd>& lambda) const;
  // data.drate_* (after calc at the same arguments).
  void calc_diff(ContactModelData& data, const ContactKinematics& kinematics,
                 const Eigen::Ref<const Eigen::VectorXd>& lambda) const;

  // How the numerical calc_diff's notice names the model: its type (a wrapper names the model
  // it wraps, a Python model its class).
  [[nodiscard]] virtual std::string differentiated_name() const;

 private:
  ocp::ContactFrame contact_;
  mutable std::once_flag numerical_notice_;
};

// Any contact model differentiated numerically (Crocoddyl's NumDiff wrappers): its calc_law, and
// the default calc_law_diff. To compare a model's analytic derivatives with the numerical ones in a
// run, or to time the difference.
class ContactModelNumDiff final : public ContactModel {
 public:
  explicit ContactModelNumDiff(std::unique_ptr<ContactModel> model);
  [[nodiscard]] const ContactModel& model() const { return *model_; }
  [[nodiscard]] std::unique_ptr<ContactModelData> make_data() const override;
  void calc_law(ContactModelData& data, const ContactKinematics& kinematics,
                const Eigen::Vector3d& lambda) const override;
  [[nodiscard]] std::string differentiated_name() const override {
    return model_->differentiated_name();
  }

 private:
  std::unique_ptr<ContactModel> model_;
};

}  // namespace ffmpc::mpc
