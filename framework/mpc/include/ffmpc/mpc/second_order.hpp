#pragma once
// The skeleton of a second-order formulation (the paper's three, sections III-V): x = (q, v, s)
// with s the formulation's own state block (nothing, the joint torques τ or the contact force λ)
// and u of size nv (the joint torques τ, or the filtered target w when τ is in the state). The
// bases own the State, the signal layout, the data wiring, the q/v split, the semi-implicit Euler
// step of (q, v) (eq. 8, 14, 24) with its derivatives, the copy of every selection signal, x0
// from a measurement and the static-torque initial guess; a formulation writes only its physics:
// q̈ and s' (`step`), their derivatives, and its dense signals.
//
// How to write one (plugins/force_feedback is a complete example):
//   class MyDynamics final : public mpc::SecondOrderDynamics {
//    public:
//     MyDynamics(std::shared_ptr<const multibody::Model> model, const ocp::ContactFrame& c,
//                double dt)
//         : SecondOrderDynamics(std::move(model), mpc::StateBlock::force, c,
//                               {{ocp::Signal::lambda_rate, /*depends_on_u=*/true}}, dt) {}
//    protected:
//     create_data()              a SecondOrderData subclass with the workspaces it needs
//     step(...)                  q̈, s' and the dense signals' values
//     acceleration_derivatives   ∂q̈/∂(q, v, u), and ∂q̈/∂s into ddq_ds
//     state_block_derivatives    the rows of s' in Fx, Fu, and the dense signals' Jacobians
//   };
// and the factory returns std::make_unique<mpc::SecondOrderFormulation>(context, dynamics, name).
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/dynamics.hpp"
#include "ffmpc/ocp/signals.hpp"

namespace ffmpc::mpc {

// What the state holds after (q, v). With `torque` the control is w (signal w), otherwise τ.
enum class StateBlock { none, torque, force };

// A signal the formulation computes (not a slice of (x, u)), of the contact's dimension.
struct DenseSignal {
  ocp::Signal signal;
  bool depends_on_u = true;  // false: its Jacobian has x columns only
};

// One node's workspace; a formulation derives from it to add its own.
struct SecondOrderData : ocp::DynamicsData {
  SecondOrderData(const ocp::Dynamics& dynamics, const multibody::Model& model);
  multibody::Data robot;   // the robot at (q, v): the node's signals.kinematics
  Eigen::MatrixXd ddq_dx;  // [∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂s] (nv x ndx)
};

// ∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂u, views into the data valid until its next use.
struct AccelerationDerivatives {
  const Eigen::MatrixXd& ddq_dq;
  const Eigen::MatrixXd& ddq_dv;
  const Eigen::MatrixXd& ddq_du;
};

class SecondOrderDynamics : public ocp::Dynamics {
 public:
  using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

  // `contact` is the frame and axes of the force signal λ (naxes 0: no contact); `dense` the
  // signals the formulation computes.
  SecondOrderDynamics(std::shared_ptr<const multibody::Model> model, StateBlock block,
                      const ocp::ContactFrame& contact, std::initializer_list<DenseSignal> dense,
                      double dt);

  [[nodiscard]] const multibody::Model& model() const { return *model_; }
  [[nodiscard]] StateBlock block() const { return block_; }
  // Size of the state block s.
  [[nodiscard]] int ns() const { return nx() - state().nq() - state().nv(); }

  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const final;
  void calc(ocp::DynamicsData& data, const ocp::ContactMode& mode, const VectorRef& x,
            const VectorRef& u) const final;
  void calc_diff(ocp::DynamicsData& data, const ocp::ContactMode& mode, const VectorRef& x,
                 const VectorRef& u) const final;
  // The default: calc_diff when a dense signal's Jacobian is needed, otherwise the joint
  // Jacobians at q when `needs.kinematics` (a formulation whose step leaves them may skip them).
  void calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode, const VectorRef& x,
                          const VectorRef& u, const ocp::DerivativeNeeds& needs) const override;

 protected:
  // The physics, in the order calc and calc_diff run them. All run in the hot loop: no
  // allocation, no failure.
  [[nodiscard]] virtual std::unique_ptr<SecondOrderData> create_data() const = 0;
  // q̈ at (q, v, s, u) (a view into the data), s' into `s_next` (size ns), and the values of the
  // dense signals.
  [[nodiscard]] virtual const Eigen::VectorXd& step(SecondOrderData& data,
                                                    const ocp::ContactMode& mode,
                                                    const VectorRef& q, const VectorRef& v,
                                                    const VectorRef& s, const VectorRef& u,
                                                    Eigen::Ref<Eigen::VectorXd> s_next) const = 0;
  // After step at the same point: ∂q̈/∂(q, v, u) and ∂q̈/∂s into `ddq_ds` (nv x ns); may write
  // the dense signals' Jacobians that come with them.
  [[nodiscard]] virtual AccelerationDerivatives acceleration_derivatives(
      SecondOrderData& data, const ocp::ContactMode& mode, const VectorRef& q, const VectorRef& v,
      const VectorRef& s, const VectorRef& u, Eigen::Ref<Eigen::MatrixXd> ddq_ds) const = 0;
  // Then, with data.ddq_dx complete: the rows of s' in data.Fx and data.Fu (the last ns) and the
  // remaining dense Jacobians. The default does nothing (s empty).
  virtual void state_block_derivatives(SecondOrderData& data, const ocp::ContactMode& mode,
                                       const VectorRef& x, const VectorRef& u) const;

 private:
  std::shared_ptr<const multibody::Model> model_;
  StateBlock block_;
};

// The Formulation of a SecondOrderDynamics: x0 = (q̂, v̂, ŝ) with ŝ = τ̂, or λ̂ along the contact
// axes in contact (0 out of contact); the initial guess τ_g(q, λ) (eq. 25.3) with λ the state's
// force, else `force`; the command u₀*. A formulation overrides what differs (torque_feedback's
// command, eq. 15).
class SecondOrderFormulation : public Formulation {
 public:
  SecondOrderFormulation(const FormulationContext& context,
                         std::shared_ptr<const SecondOrderDynamics> dynamics,
                         std::string_view name);

  [[nodiscard]] std::string_view name() const final { return name_; }
  [[nodiscard]] const SecondOrderDynamics& second_order() const { return *second_order_; }

  void measurement_to_state(FormulationData& data, const Measurement& measurement,
                            const ocp::ContactMode& contact,
                            Eigen::Ref<Eigen::VectorXd> x0) const override;
  void initial_control(FormulationData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const ocp::ContactMode& contact, const Eigen::Vector3d& force,
                       Eigen::Ref<Eigen::VectorXd> u) const override;
  void command(FormulationData& data, std::span<const Eigen::VectorXd> xs,
               std::span<const Eigen::VectorXd> us, const Measurement& measurement,
               Eigen::Ref<Eigen::VectorXd> tau) const override;

 private:
  std::shared_ptr<const SecondOrderDynamics> second_order_;
  std::string name_;
};

}  // namespace ffmpc::mpc
