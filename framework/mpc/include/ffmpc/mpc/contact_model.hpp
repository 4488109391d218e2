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
//
// How to write one (see examples/hunt_crossley for a complete out-of-tree plugin):
//   class MyModel final : public ffmpc::mpc::ContactModel {
//     MyModel(const ContactModelContext& c, ...) : ContactModel(c.axes) {}
//     void calc(ContactModelData&, const ContactKinematics&, lambda) const override;
//     void calc_diff(ContactModelData&, const ContactKinematics&, lambda) const override;
//   };
//   registry.add<ffmpc::mpc::ContactModel>("my_model", factory);
// The factory reads its own keys of `[controller.contact]` (every other key of that table is the
// formulation's) and fails on bad values with view.error(key, ...).
#include <functional>
#include <memory>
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
  // data.drate_* (after calc at the same arguments).
  virtual void calc_diff(ContactModelData& data, const ContactKinematics& kinematics,
                         const Eigen::Ref<const Eigen::VectorXd>& lambda) const = 0;

 private:
  ocp::ContactFrame contact_;
};

}  // namespace ffmpc::mpc
