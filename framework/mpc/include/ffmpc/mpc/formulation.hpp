#pragma once
// Formulation: an MPC formulation (the paper's classical, torque-feedback and force-feedback MPC
// are plugins, as a user's would be), loaded by name (`[controller] formulation = "..."`). It
// provides the State and the running Dynamics of the OCP, maps a measurement to x0, gives the
// initial guess of u, and maps a solution to the torque command sent to the robot.
//
// Per-node contact: the Dynamics is shared by every node; each node's ocp::ContactMode (active,
// anchor) is set by the task (task.hpp). For a soft contact model the task sets the anchor when
// the contact becomes active (e.g. to contact_position(x0), the study's "reset anchor"); out of
// contact the force state is 0. For a rigid contact the anchor is p_anchor of the Baumgarte term.
//
// Config keys: a formulation's factory reads its own keys of [controller] and its sub-tables
// (each plugin documents them; unknown keys are errors) and leaves the others to the framework.
// The framework's helpers for them: [controller.contact] `axes` (read_contact_axes) and, for a
// rigid contact, `baumgarte` (read_rigid_contact); docs/config.md lists them.
//
// Measurement convention: q̂, v̂, τ̂ as the plant measured them, and λ̂ the 3D force the
// environment applies on the robot at the contact frame, in world axes (+z when pressing down on
// a table). A formulation uses the components on its force axes.
#include <functional>
#include <memory>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/multibody/contact_dynamics.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/dynamics.hpp"
#include "ffmpc/ocp/signals.hpp"
#include "ffmpc/ocp/state.hpp"

namespace ffmpc::plugin {
class Registry;
}

namespace ffmpc::mpc {

// What a formulation's factory gets besides its config table.
struct FormulationContext {
  std::shared_ptr<const multibody::Model> model;  // the robot (locked joints removed)
  multibody::FrameId contact_frame;
  double dt = 0.0;           // OCP node step Δt (s)
  double mpc_rate_hz = 0.0;  // re-planning rate; torque_feedback's ε = (1 / rate) / Δt (eq. 15)
  // To create a contact model by name (force_feedback); lives as long as the formulation.
  std::reference_wrapper<const plugin::Registry> registry;
};

// One measurement of the robot, borrowed.
struct Measurement {
  Eigen::Ref<const Eigen::VectorXd> q;
  Eigen::Ref<const Eigen::VectorXd> v;
  Eigen::Ref<const Eigen::VectorXd> tau;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // λ̂, world axes, on the robot
};

// Workspace of the non-hot-loop helpers (initial guess, command, contact position).
struct FormulationData {
  explicit FormulationData(const multibody::Model& model) : robot(model) {}
  virtual ~FormulationData() = default;
  FormulationData(const FormulationData&) = delete;
  FormulationData& operator=(const FormulationData&) = delete;
  multibody::Data robot;
};

class Formulation {
 public:
  static constexpr std::string_view plugin_kind = "formulation";
  static constexpr std::string_view config_table = "controller";
  // `controller` is the config's [controller] table; the formulation reads its sub-tables
  // [controller.contact] and [controller.actuation] (see the header comment).
  using Factory = std::function<Result<std::unique_ptr<Formulation>>(
      const FormulationContext& context, const ConfigView& controller)>;

  Formulation(const FormulationContext& context, std::shared_ptr<const ocp::State> state,
              std::shared_ptr<const ocp::Dynamics> dynamics);
  virtual ~Formulation() = default;
  Formulation(const Formulation&) = delete;
  Formulation& operator=(const Formulation&) = delete;

  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] const std::shared_ptr<const ocp::State>& state() const { return state_; }
  // The running dynamics, shared by every node (terminal included).
  [[nodiscard]] const std::shared_ptr<const ocp::Dynamics>& dynamics() const { return dynamics_; }
  [[nodiscard]] int nx() const { return state_->nx(); }
  [[nodiscard]] int nu() const { return dynamics_->nu(); }
  [[nodiscard]] const ocp::ContactFrame& contact() const {
    return dynamics_->signal_layout().contact;
  }
  [[nodiscard]] const multibody::Model& model() const { return *model_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] double mpc_rate_hz() const { return mpc_rate_hz_; }

  [[nodiscard]] virtual std::unique_ptr<FormulationData> make_data() const;

  // x0 from a measurement (size nx). `contact` is node 0's mode: out of contact a force state is 0.
  virtual void measurement_to_state(FormulationData& data, const Measurement& measurement,
                                    const ocp::ContactMode& contact,
                                    Eigen::Ref<Eigen::VectorXd> x0) const = 0;
  // Initial guess of u at x (size nu): the static torque τ_g(q, λ) = g(q) - Jᵀλ (eq. 25.3), with
  // λ the force of x (force_feedback), or `force` (world axes, e.g. the reference) when in contact.
  virtual void initial_control(FormulationData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const ocp::ContactMode& contact, const Eigen::Vector3d& force,
                               Eigen::Ref<Eigen::VectorXd> u) const = 0;
  // The torque command (size nv) from a solution xs (N + 1 states), us (N controls) and the
  // measurement the solve started from: u₀* (classical, force_feedback) or
  // τ̃ = τ̂ + ε(τ₁* - τ̂) (torque_feedback, eq. 15).
  virtual void command(FormulationData& data, std::span<const Eigen::VectorXd> xs,
                       std::span<const Eigen::VectorXd> us, const Measurement& measurement,
                       Eigen::Ref<Eigen::VectorXd> tau) const = 0;

  // The guess at rest at x: every state x, every control initial_control(x) with no force (the
  // offline solve's guess, u = τ_g(q0)). xs has N + 1 entries, us N.
  void rest_guess(FormulationData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const ocp::ContactMode& contact, std::span<Eigen::VectorXd> xs,
                  std::span<Eigen::VectorXd> us) const;

  // Position of the contact frame's origin at x's q (world), e.g. the anchor at activation.
  [[nodiscard]] Eigen::Vector3d contact_position(FormulationData& data,
                                                 const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  std::shared_ptr<const multibody::Model> model_;
  double dt_;
  double mpc_rate_hz_;
  std::shared_ptr<const ocp::State> state_;
  std::shared_ptr<const ocp::Dynamics> dynamics_;
};

// [controller.contact] `axes`: the force components, in LOCAL_WORLD_ALIGNED axes.
struct ContactAxesKeys {
  std::string axes = "z";
  static void declare(Declaration<ContactAxesKeys>& d);
};
// ... and for a rigid contact the Baumgarte gains of a_ref = -K_p (p - p_anchor) - K_d ṗ.
struct RigidContactKeys {
  ContactAxesKeys axes;
  Eigen::Vector2d baumgarte = Eigen::Vector2d(0.0, 10.0);  // the study's
  static void declare(Declaration<RigidContactKeys>& d);
};
// The keys of [controller] a rigid-contact formulation reads: the table contact and its keys.
[[nodiscard]] KeyList rigid_contact_formulation_keys();

// Parses [controller.contact] `axes` into the force axes of `frame`.
[[nodiscard]] Result<ocp::ContactFrame> read_contact_axes(const ConfigView& contact,
                                                          multibody::FrameId frame);
// The rigid contact of classical and torque_feedback from [controller.contact] (RigidContactKeys).
[[nodiscard]] Result<multibody::RigidContact> read_rigid_contact(const ConfigView& contact,
                                                                 multibody::FrameId frame);
// The same from the [controller] table: reads its [controller.contact] table with
// read_rigid_contact and rejects the keys left unread in it.
[[nodiscard]] Result<multibody::RigidContact> read_controller_rigid_contact(
    const ConfigView& controller, multibody::FrameId frame);

}  // namespace ffmpc::mpc
