// Force-feedback MPC (section V): x = (q, v, λ), u = τ, λ the measured contact force (world axes
// at the contact point). q̈ = ABA(q, v, τ, Jᵀλ) (eq. 20) and λ̇ from the configured ContactModel
// (linear visco-elastic by default, eq. 18) evaluated at the contact kinematics
// (Δp = p - p_c, ṗ, p̈ the classical acceleration at (q, v, q̈)). Derivatives eq. 22-23 (with the
// errata: eq. 23a's last product is J ∂q̈/∂q, and λ fixed in world axes has its own q-derivative).
// Semi-implicit Euler for (q, v), explicit Euler for λ (eq. 24). Command u₀*.
// Out of contact: free dynamics, λ' = λ, λ̇ = 0 (measurement_to_state puts 0 in the force state).
// Its keys (declared below, listed in docs/config.md): [controller.contact] and its model's.
#include <array>
#include <memory>
#include <utility>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/mpc/second_order.hpp"
#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/frames.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics_derivatives.hpp"
#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "linear_contact_model.hpp"

namespace ffmpc::formulations {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;

struct ForceFeedbackData final : mpc::SecondOrderData {
  ForceFeedbackData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                    const mpc::ContactModel& contact_model)
      : SecondOrderData(dynamics, model), contact(contact_model.make_data()) {
    const auto nv = model.nv;
    const Eigen::Index nc = contact_model.dim();
    dvel_dq = MatrixXd::Zero(3, nv);
    dacc_dq = MatrixXd::Zero(3, nv);
    dacc_dv = MatrixXd::Zero(3, nv);
    G = MatrixXd::Zero(nc, nv);
  }
  std::unique_ptr<mpc::ContactModelData> contact;
  multibody::ExternalForce force;
  mpc::ContactKinematics kinematics;
  MatrixXd dvel_dq;           // ∂ṗ/∂q (3 x nv)
  MatrixXd dacc_dq, dacc_dv;  // ∂p̈/∂q, ∂p̈/∂v at fixed q̈ (3 x nv)
  MatrixXd G;                 // ∂λ̇/∂p̈ J (nc x nv): λ̇'s dependence through q̈
};

class ForceFeedbackDynamics final : public mpc::SecondOrderDynamics {
 public:
  ForceFeedbackDynamics(std::shared_ptr<const multibody::Model> model,
                        std::unique_ptr<mpc::ContactModel> contact_model, double dt)
      : SecondOrderDynamics(std::move(model), mpc::StateBlock::force, contact_model->contact(),
                            {{Signal::lambda_rate, /*depends_on_u=*/true}}, dt),
        contact_model_(std::move(contact_model)) {}

  [[nodiscard]] const mpc::ContactModel& contact_model() const { return *contact_model_; }

  // The terminal node (ocp/dynamics.hpp): only the Jacobian of the force rate λ̇ needs the
  // dynamics derivatives; calc's aba left the kinematics at (q, v) with the joint Jacobians
  // (multibody/aba.hpp), all that the frame costs read.
  void calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode, const VectorRef& x,
                          const VectorRef& u, const ocp::DerivativeNeeds& needs) const override {
    if (needs.dense_jacobian(signal_layout())) calc_diff(data, mode, x, u);
  }

 protected:
  [[nodiscard]] std::unique_ptr<mpc::SecondOrderData> create_data() const override {
    auto d = std::make_unique<ForceFeedbackData>(*this, model(), *contact_model_);
    d->force = {contact_model_->contact().frame, multibody::ReferenceFrame::local_world_aligned,
                multibody::Force::Zero()};
    return d;
  }

  // Out of contact: free dynamics, λ' = λ.
  [[nodiscard]] const VectorXd& step(mpc::SecondOrderData& data, const ocp::ContactMode& mode,
                                     const VectorRef& q, const VectorRef& v,
                                     const VectorRef& lambda, const VectorRef& tau,
                                     Eigen::Ref<VectorXd> lambda_next) const override {
    auto& d = static_cast<ForceFeedbackData&>(data);
    auto& rate = d.signals.value(Signal::lambda_rate);
    if (!mode.active) {
      rate.setZero();
      lambda_next = lambda;
      return multibody::aba(model(), d.robot, q, v, tau);
    }
    set_force(d, lambda);
    const auto& ddq = multibody::aba(model(), d.robot, q, v, tau, d.force);  // eq. 20
    contact_kinematics(d, mode.anchor);  // ABA left the kinematics of (q, v, q̈)
    contact_model_->calc(*d.contact, d.kinematics, lambda);
    rate = d.contact->rate;
    lambda_next = lambda + dt() * rate;  // eq. 24
    return ddq;
  }

  // calc ran at this (x, u) (the Dynamics contract, ocp/dynamics.hpp): its aba, the force it
  // applied and the contact kinematics are in d; the derivatives reuse them.
  // ∂q̈/∂q, ∂q̈/∂v with λ fixed in world axes; ∂q̈/∂τ = M⁻¹; ∂q̈/∂λ = M⁻¹Jᵀ (eq. 22).
  [[nodiscard]] mpc::AccelerationDerivatives acceleration_derivatives(
      mpc::SecondOrderData& data, const ocp::ContactMode& mode, const VectorRef& /*q*/,
      const VectorRef& /*v*/, const VectorRef& /*lambda*/, const VectorRef& /*tau*/,
      Eigen::Ref<MatrixXd> ddq_dlambda) const override {
    auto& d = static_cast<ForceFeedbackData&>(data);
    if (!mode.active) {
      multibody::compute_aba_derivatives_after_aba(model(), d.robot);
      ddq_dlambda.setZero();
    } else {
      multibody::compute_aba_derivatives_after_aba(model(), d.robot, d.force);
      const auto& axes = contact_model_->contact().axes;
      for (int i = 0; i < contact_model_->dim(); ++i) {
        ddq_dlambda.col(i) = d.robot.ddq_dforce.col(axes[static_cast<std::size_t>(i)]);
      }
    }
    return {d.robot.ddq_dq, d.robot.ddq_dv, d.robot.Minv};
  }

  void state_block_derivatives(mpc::SecondOrderData& data, const ocp::ContactMode& mode,
                               const VectorRef& x, const VectorRef& /*u*/) const override {
    auto& d = static_cast<ForceFeedbackData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const int nc = contact_model_->dim();
    auto& drate = d.signals.jacobian(Signal::lambda_rate);
    if (!mode.active) {
      d.Fx.bottomRows(nc).setZero();
      d.Fx.bottomRightCorner(nc, nc).setIdentity();
      d.Fu.bottomRows(nc).setZero();
      drate.setZero();
      return;
    }
    // d.kinematics: the contact kinematics at (q, v, q̈) that calc computed.
    contact_model_->calc_diff(*d.contact, d.kinematics, x.tail(nc));
    const auto frame = contact_model_->contact().frame;
    multibody::frame_point_derivatives(model(), d.robot, frame, d.dvel_dq, d.dacc_dq, d.dacc_dv);
    // Eq. 23 with the errata: p̈ = p̈(q, v, q̈) and q̈ = q̈(q, v, λ, τ), so λ̇'s total derivatives
    // get G ∂q̈/∂x with G = ∂λ̇/∂p̈ J; ∂q̈/∂τ = M⁻¹ gives ∂λ̇/∂τ = G M⁻¹.
    // The contact frame's LOCAL_WORLD_ALIGNED Jacobian, shared with the node's frame costs.
    const multibody::Matrix6X& J = d.signals.frame_jacobian_lwa(frame);
    switch (nc) {
      case 1: rate_derivatives<1>(d, J, nq, nv); break;
      case 3: rate_derivatives<3>(d, J, nq, nv); break;
      default: rate_derivatives_generic(d, J.topRows<3>(), nq, nv, nc); break;
    }
    // λ' = λ + Δt λ̇ (eq. 24).
    d.Fx.bottomRows(nc) = dt() * drate.leftCols(nq + nv + nc);
    d.Fx.bottomRightCorner(nc, nc).diagonal().array() += 1.0;
    d.Fu.bottomRows(nc) = dt() * drate.rightCols(nv);
  }

 private:
  // λ̇'s Jacobian for NC force axes in one pass over the columns, every entry one short sum
  // (NC = 1, 3; the few-row dynamic products cost more in set-up than in arithmetic):
  //   G = ∂λ̇/∂p̈ J (λ̇'s dependence through q̈), then
  //   ∂λ̇/∂q = G ∂q̈/∂q + ∂λ̇/∂Δp J + ∂λ̇/∂ṗ ∂ṗ/∂q + ∂λ̇/∂p̈ ∂p̈/∂q,
  //   ∂λ̇/∂v = G ∂q̈/∂v + ∂λ̇/∂ṗ J + ∂λ̇/∂p̈ ∂p̈/∂v,
  //   ∂λ̇/∂λ = G ∂q̈/∂λ + ∂λ̇/∂λ (model), ∂λ̇/∂τ = G M⁻¹.
  template <int NC>
  void rate_derivatives(ForceFeedbackData& d, const multibody::Matrix6X& Jf, int nq, int nv) const {
    const auto& c = *d.contact;
    auto& drate = d.signals.jacobian(Signal::lambda_rate);
    const Eigen::Index ldr = drate.outerStride();
    double Da[3][NC], Dv[3][NC], Dd[3][NC];  // [column k][row r] of the NC x 3 model blocks
    for (int k = 0; k < 3; ++k) {
      for (int r = 0; r < NC; ++r) {
        Da[k][r] = c.drate_dacceleration(r, k);
        Dv[k][r] = c.drate_dvelocity(r, k);
        Dd[k][r] = c.drate_ddeflection(r, k);
      }
    }
    // Applies the NC x 3 block A to the 3-vector x, accumulating into out.
    auto apply = [](const double(&A)[3][NC], const double* x, std::array<double, NC>& out) {
      for (int k = 0; k < 3; ++k) {
        for (int r = 0; r < NC; ++r) out[static_cast<std::size_t>(r)] += A[k][r] * x[k];
      }
    };
    double* G = d.G.data();  // NC x nv
    for (int j = 0; j < nv; ++j) {
      std::array<double, NC> g{};
      apply(Da, Jf.data() + 6 * j, g);
      for (int r = 0; r < NC; ++r) G[j * NC + r] = g[static_cast<std::size_t>(r)];
    }
    // G times the nv-long column x.
    auto g_times = [&](const double* x) {
      std::array<double, NC> out{};
      for (int k = 0; k < nv; ++k) {
        for (int r = 0; r < NC; ++r) out[static_cast<std::size_t>(r)] += G[k * NC + r] * x[k];
      }
      return out;
    };
    auto put = [&](int col, const std::array<double, NC>& v) {
      double* o = drate.data() + col * ldr;
      for (int r = 0; r < NC; ++r) o[r] = v[static_cast<std::size_t>(r)];
    };
    const auto& R = d.robot;
    for (int j = 0; j < nv; ++j) {
      std::array<double, NC> q = g_times(R.ddq_dq.data() + j * R.ddq_dq.outerStride());
      apply(Dd, Jf.data() + 6 * j, q);
      apply(Dv, d.dvel_dq.data() + 3 * j, q);
      apply(Da, d.dacc_dq.data() + 3 * j, q);
      put(j, q);
      std::array<double, NC> v = g_times(R.ddq_dv.data() + j * R.ddq_dv.outerStride());
      apply(Dv, Jf.data() + 6 * j, v);
      apply(Da, d.dacc_dv.data() + 3 * j, v);
      put(nq + j, v);
      put(nq + nv + NC + j, g_times(R.Minv.data() + j * R.Minv.outerStride()));
    }
    const auto& axes = contact_model_->contact().axes;
    for (int i = 0; i < NC; ++i) {
      const auto a = static_cast<Eigen::Index>(axes[static_cast<std::size_t>(i)]);
      std::array<double, NC> l = g_times(R.ddq_dforce.data() + a * R.ddq_dforce.outerStride());
      for (int r = 0; r < NC; ++r) l[static_cast<std::size_t>(r)] += c.drate_dlambda(r, i);
      put(nq + nv + i, l);
    }
  }

  // The same with Eigen products, for other numbers of axes.
  void rate_derivatives_generic(ForceFeedbackData& d, const Eigen::Ref<const MatrixXd>& J, int nq,
                                int nv, int nc) const {
    const auto& c = *d.contact;
    auto& drate = d.signals.jacobian(Signal::lambda_rate);
    d.G.noalias() = c.drate_dacceleration * J;
    auto drate_dq = drate.leftCols(nq);
    auto drate_dv = drate.middleCols(nq, nv);
    drate.leftCols(nq + nv + nc).noalias() = d.G * d.ddq_dx;
    drate_dq.noalias() += c.drate_ddeflection * J;
    drate_dq.noalias() += c.drate_dvelocity * d.dvel_dq;
    drate_dq.noalias() += c.drate_dacceleration * d.dacc_dq;
    drate_dv.noalias() += c.drate_dvelocity * J;
    drate_dv.noalias() += c.drate_dacceleration * d.dacc_dv;
    drate.middleCols(nq + nv, nc) += c.drate_dlambda;
    drate.rightCols(nv).noalias() = d.G * d.robot.Minv;
  }

  void set_force(ForceFeedbackData& d, const Eigen::Ref<const VectorXd>& lambda) const {
    d.force.wrench.setZero();
    const auto& axes = contact_model_->contact().axes;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      d.force.wrench[axes[static_cast<std::size_t>(i)]] = lambda[i];
    }
  }

  // Δp, ṗ, p̈ (world-aligned) from the robot kinematics at (q, v, q̈) that aba or
  // compute_aba_derivatives left in d.robot (oMi, ov, oa).
  void contact_kinematics(ForceFeedbackData& d, const Eigen::Vector3d& anchor) const {
    const auto frame = contact_model_->contact().frame;
    constexpr auto lwa = multibody::ReferenceFrame::local_world_aligned;
    d.kinematics.deflection =
        multibody::update_frame_placement(model(), d.robot, frame).translation - anchor;
    d.kinematics.velocity = multibody::frame_velocity(model(), d.robot, frame, lwa).head<3>();
    d.kinematics.acceleration =
        multibody::frame_classical_acceleration(model(), d.robot, frame, lwa);
  }

  std::unique_ptr<mpc::ContactModel> contact_model_;
};

// Its keys of [controller.contact] (the contact model reads its own there too).
struct ContactKeys {
  mpc::ContactAxesKeys axes;
  std::string model = "linear";
  static void declare(Declaration<ContactKeys>& d) {
    d.embed(&ContactKeys::axes);
    d.key("model", &ContactKeys::model)
        .doc("the contact model: a registry entry of kind contact_model");
  }
};
struct ContactTable {
  ContactKeys contact;
  static void declare(Declaration<ContactTable>& d) {
    d.key("contact", &ContactTable::contact).required().doc("the contact and its model");
  }
};

Result<std::unique_ptr<mpc::Formulation>> make_force_feedback(
    const mpc::FormulationContext& context, const ConfigView& controller) {
  auto contact = controller.table("contact");
  if (!contact) return std::unexpected(std::move(contact.error()));
  const ContactKeys keys = FFMPC_TRY(parse<ContactKeys>(*contact));
  const ocp::ContactFrame axes = FFMPC_TRY(mpc::read_contact_axes(*contact, context.contact_frame));
  auto model = context.registry.get().create<mpc::ContactModel>(
      keys.model, mpc::ContactModelContext{axes}, *contact);
  if (!model) return std::unexpected(contact->locate(std::move(model.error()), "model"));
  if ((*model)->dim() != axes.naxes) {
    return std::unexpected(
        contact->error("model", "the contact model's dimension does not match `axes`"));
  }
  if (auto done = contact->finish(); !done) return std::unexpected(std::move(done.error()));
  auto dynamics =
      std::make_shared<const ForceFeedbackDynamics>(context.model, std::move(*model), context.dt);
  return std::make_unique<mpc::SecondOrderFormulation>(context, std::move(dynamics),
                                                       "force_feedback");
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("force_feedback", make_force_feedback, keys<ContactTable>());
  registry.add<mpc::ContactModel>("linear", make_linear_contact_model, linear_contact_model_keys());
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
