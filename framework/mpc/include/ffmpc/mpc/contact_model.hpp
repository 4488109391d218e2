#pragma once
// ContactModel: the soft contact force dynamics λ̇ = g(Δp, ṗ, p̈, λ) of the force-feedback MPC
// (section V). The force_feedback formulation owns one, chosen by name from the config
// (`[controller.contact] model = "linear"`, or the name a plugin registered), and chains its
// partial derivatives through the kinematic derivatives of the contact point (eq. 23).
//
// Conventions:
// - Everything is in LOCAL_WORLD_ALIGNED axes at the contact frame (world axes at the contact
//   point): Δp = p(q) - p_c (p_c the node's anchor, ContactMode::anchor), ṗ = J(q) q̇, and p̈ the
//   classical linear acceleration of the contact point (J q̈ + J̇ q̇ + ω × ṗ: DESIGN errata).
//   The kinematic inputs are always 3-vectors; the model reads the components it needs.
// - λ is the force the environment applies on the robot (positive along +z when the robot
//   presses down on a table), of size dim(): the LOCAL_WORLD_ALIGNED components listed by
//   `axes()` (1D: {2}, the normal z; 3D: {0, 1, 2}).
// - calc writes the rate; calc_diff (after calc, same arguments) the four partial derivatives.
//   Both run in the solver's hot loop: no allocation (workspaces come from make_data), no failure.
// - calc_diff is optional: a model that implements only calc is differentiated numerically (the
//   default calc_diff: central differences of calc over the 9 + dim inputs, the step chosen per
//   entry; 2 (9 + dim) + 1 calls of calc), and the log says so once. `ffmpc check --derivatives`
//   checks an analytic calc_diff against the same differences.
//
// How to write one (see examples/hunt_crossley for a complete out-of-tree plugin; a test
// compiles and checks this snippet, the lines between its markers):
// clang-format off
// contact-model-snippet-begin
//   #include "ffmpc/mpc/contact_model.hpp"
//   #include "ffmpc/plugin/abi.hpp"
//
//   // λ̇ = -k ṗ on each force axis (λ along the contact's axes, see above).
//   class Spring final : public ffmpc::mpc::ContactModel {
//    public:
//     Spring(const ffmpc::mpc::ContactModelContext& c, double k) : ContactModel(c.contact), k_(k) {}
//     void calc(ffmpc::mpc::ContactModelData& data, const ffmpc::mpc::ContactKinematics& kin,
//               const Eigen::Ref<const Eigen::VectorXd>& /*lambda*/) const override {
//       for (int i = 0; i < dim(); ++i) data.rate[i] = -k_ * kin.velocity[contact().axes[i]];
//     }
//     // Optional: calc_diff, the analytic derivatives (default: numerical).
//
//    private:
//     double k_;
//   };
//
//   ffmpc::Result<std::unique_ptr<ffmpc::mpc::ContactModel>> make_spring(
//       const ffmpc::mpc::ContactModelContext& context, const ffmpc::ConfigView& contact) {
//     auto k = contact.get_double("gain", 1000.0, ffmpc::non_negative());
//     if (!k) return std::unexpected(std::move(k.error()));
//     return std::make_unique<Spring>(context, *k);
//   }
//
//   void register_factories(ffmpc::plugin::Registry& registry) {
//     registry.add<ffmpc::mpc::ContactModel>("spring", make_spring);
//   }
//   FFMPC_PLUGIN("1.0.0", register_factories)
// contact-model-snippet-end
// clang-format on
// The factory reads its own keys of `[controller.contact]` (every other key of that table is the
// formulation's) and fails on bad values with view.error(key, ...).
#include <functional>
#include <memory>
#include <mutex>
#include <string_view>
#include <typeinfo>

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

struct ContactModelData {
  explicit ContactModelData(int dim);
  virtual ~ContactModelData() = default;
  ContactModelData(const ContactModelData&) = delete;
  ContactModelData& operator=(const ContactModelData&) = delete;

  Eigen::VectorXd rate;                 // λ̇ (dim)
  Eigen::MatrixXd drate_ddeflection;    // ∂λ̇/∂Δp (dim x 3)
  Eigen::MatrixXd drate_dvelocity;      // ∂λ̇/∂ṗ (dim x 3)
  Eigen::MatrixXd drate_dacceleration;  // ∂λ̇/∂p̈ (dim x 3)
  Eigen::MatrixXd drate_dlambda;        // ∂λ̇/∂λ (dim x dim)
  // Workspace of the numerical calc_diff.
  Eigen::VectorXd numdiff_rate;
  Eigen::VectorXd numdiff_plus;
  Eigen::VectorXd numdiff_lambda;
};

class ContactModel {
 public:
  static constexpr std::string_view plugin_kind = "contact_model";
  // `contact` is the config's [controller.contact] table.
  using Factory = std::function<Result<std::unique_ptr<ContactModel>>(
      const ContactModelContext& context, const ConfigView& contact)>;

  explicit ContactModel(const ocp::ContactFrame& contact);
  virtual ~ContactModel() = default;

  [[nodiscard]] int dim() const { return contact_.naxes; }
  [[nodiscard]] const ocp::ContactFrame& contact() const { return contact_; }

  // The default allocates a ContactModelData of dim(); override to add workspaces.
  [[nodiscard]] virtual std::unique_ptr<ContactModelData> make_data() const;
  // data.rate = λ̇.
  virtual void calc(ContactModelData& data, const ContactKinematics& kinematics,
                    const Eigen::Ref<const Eigen::VectorXd>& lambda) const = 0;
  // data.drate_* (after calc at the same arguments). The default differentiates calc
  // numerically (header comment) and leaves data as calc left it.
  virtual void calc_diff(ContactModelData& data, const ContactKinematics& kinematics,
                         const Eigen::Ref<const Eigen::VectorXd>& lambda) const;

 protected:
  // The type the numerical calc_diff's notice names (a wrapper names the model it wraps).
  [[nodiscard]] virtual const std::type_info& differentiated_type() const { return typeid(*this); }

 private:
  ocp::ContactFrame contact_;
  mutable std::once_flag numerical_notice_;
};

// Any contact model differentiated numerically (Crocoddyl's NumDiff wrappers): its calc, and the
// default calc_diff. To compare a model's analytic derivatives with the numerical ones in a run,
// or to time the difference.
class ContactModelNumDiff final : public ContactModel {
 public:
  explicit ContactModelNumDiff(std::unique_ptr<ContactModel> model);
  [[nodiscard]] const ContactModel& model() const { return *model_; }
  [[nodiscard]] std::unique_ptr<ContactModelData> make_data() const override;
  void calc(ContactModelData& data, const ContactKinematics& kinematics,
            const Eigen::Ref<const Eigen::VectorXd>& lambda) const override;

 protected:
  [[nodiscard]] const std::type_info& differentiated_type() const override {
    return typeid(*model_);
  }

 private:
  std::unique_ptr<ContactModel> model_;
};

}  // namespace ffmpc::mpc
