// Force-feedback MPC (section V): x = (q, v, λ), u = τ, λ the measured contact force (world axes
// at the contact point). q̈ = ABA(q, v, τ, Jᵀλ) (eq. 20) and λ̇ from the configured ContactModel
// (linear visco-elastic by default, eq. 18) evaluated at the contact kinematics
// (Δp = p - p_c, ṗ, p̈ the classical acceleration at (q, v, q̈)). Derivatives eq. 22-23 (with the
// errata: eq. 23a's last product is J ∂q̈/∂q, and λ fixed in world axes has its own q-derivative).
// Semi-implicit Euler for (q, v), explicit Euler for λ (eq. 24). Command u₀*.
// Out of contact: free dynamics, λ' = λ, λ̇ = 0 (measurement_to_state puts 0 in the force state).
#include <array>
#include <cassert>
#include <memory>
#include <span>
#include <string_view>
#include <utility>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/semi_implicit_euler.hpp"
#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/frames.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics_derivatives.hpp"
#include "ffmpc/multibody/static_torque.hpp"
#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::formulations {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;
using ocp::SignalShape;

// out (=, +=) A B for the contact's few rows (A is nc x k with nc = NC rows, k <= nv): at these
// sizes Eigen's dynamic-size product, and loops of a run-time length over the rows, cost more in
// set-up than in arithmetic; here each entry is one k-long sum with the rows unrolled.
template <int NC, bool Accumulate>
void small_product(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                   Eigen::Ref<MatrixXd> out) {
  assert(A.rows() == NC && A.cols() == B.rows() && out.rows() == NC && out.cols() == B.cols());
  const Eigen::Index depth = A.cols();
  const double* a = A.data();
  const Eigen::Index lda = A.outerStride();
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    const double* b = B.data() + j * B.outerStride();
    std::array<double, NC> sum{};
    for (Eigen::Index k = 0; k < depth; ++k) {
      for (int r = 0; r < NC; ++r) sum[static_cast<std::size_t>(r)] += a[k * lda + r] * b[k];
    }
    double* o = out.data() + j * out.outerStride();
    for (int r = 0; r < NC; ++r) {
      o[r] =
          Accumulate ? o[r] + sum[static_cast<std::size_t>(r)] : sum[static_cast<std::size_t>(r)];
    }
  }
}

template <bool Accumulate>
void small_product(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                   Eigen::Ref<MatrixXd> out) {
  switch (A.rows()) {
    case 1: small_product<1, Accumulate>(A, B, out); break;
    case 3: small_product<3, Accumulate>(A, B, out); break;
    default:
      if constexpr (Accumulate) {
        out.noalias() += A * B;
      } else {
        out.noalias() = A * B;
      }
  }
}
void set_product(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                 Eigen::Ref<MatrixXd> out) {
  small_product<false>(A, B, out);
}
void add_product(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                 Eigen::Ref<MatrixXd> out) {
  small_product<true>(A, B, out);
}

ocp::SignalLayout force_feedback_layout(int nq, int nv, int nc, const ocp::ContactFrame& contact) {
  ocp::SignalLayout layout;
  layout.ndx = nq + nv + nc;
  layout.nu = nv;
  layout[Signal::q] = SignalShape::selection(nq, 0);
  layout[Signal::v] = SignalShape::selection(nv, nq);
  layout[Signal::tau] = SignalShape::selection(nv, layout.ndx);
  layout[Signal::lambda] = SignalShape::selection(nc, nq + nv);
  layout[Signal::lambda_rate] = SignalShape::dense(nc, 0, layout.nz());
  layout.contact = contact;
  return layout;
}

struct ForceFeedbackData final : ocp::DynamicsData {
  ForceFeedbackData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                    const mpc::ContactModel& contact_model)
      : DynamicsData(dynamics), robot(model), contact(contact_model.make_data()) {
    const auto nv = static_cast<Eigen::Index>(model.nv);
    const Eigen::Index nc = contact_model.dim();
    ddq_dx = MatrixXd::Zero(nv, dynamics.ndx());
    dvel_dq = MatrixXd::Zero(3, nv);
    dacc_dq = MatrixXd::Zero(3, nv);
    dacc_dv = MatrixXd::Zero(3, nv);
    G = MatrixXd::Zero(nc, nv);
    GMinv = MatrixXd::Zero(nc, nv);
  }
  multibody::Data robot;
  std::unique_ptr<mpc::ContactModelData> contact;
  multibody::ExternalForce force;
  mpc::ContactKinematics kinematics;
  MatrixXd ddq_dx;            // [∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂λ]
  MatrixXd dvel_dq;           // ∂ṗ/∂q (3 x nv)
  MatrixXd dacc_dq, dacc_dv;  // ∂p̈/∂q, ∂p̈/∂v at fixed q̈ (3 x nv)
  MatrixXd G;                 // ∂λ̇/∂p̈ J (nc x nv): λ̇'s dependence through q̈
  MatrixXd GMinv;             // G M⁻¹ = ∂λ̇/∂τ (nc x nv)
};

class ForceFeedbackDynamics final : public ocp::Dynamics {
 public:
  ForceFeedbackDynamics(std::shared_ptr<const multibody::Model> model,
                        std::unique_ptr<mpc::ContactModel> contact_model, double dt)
      : Dynamics(
            std::make_shared<ocp::State>(ocp::StateLayout{
                static_cast<int>(model->nq), static_cast<int>(model->nv), 0, contact_model->dim()}),
            static_cast<int>(model->nv), dt,
            force_feedback_layout(static_cast<int>(model->nq), static_cast<int>(model->nv),
                                  contact_model->dim(), contact_model->contact())),
        model_(std::move(model)),
        contact_model_(std::move(contact_model)) {}

  [[nodiscard]] const mpc::ContactModel& contact_model() const { return *contact_model_; }

  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const override {
    auto d = std::make_unique<ForceFeedbackData>(*this, *model_, *contact_model_);
    d->force = {contact_model_->contact().frame, multibody::ReferenceFrame::local_world_aligned,
                multibody::Force::Zero()};
    d->signals.model = model_.get();
    d->signals.kinematics = &d->robot;
    return d;
  }

  void calc(ocp::DynamicsData& data, const ocp::ContactMode& mode,
            const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    auto& d = static_cast<ForceFeedbackData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const int nc = contact_model_->dim();
    const auto q = x.head(nq);
    const auto v = x.segment(nq, nv);
    const auto lambda = x.tail(nc);
    auto& rate = d.signals.value(Signal::lambda_rate);
    if (mode.active) {
      set_force(d, lambda);
      const auto& ddq = multibody::aba(*model_, d.robot, q, v, u, d.force);  // eq. 20
      contact_kinematics(d, mode.anchor);  // ABA left the kinematics of (q, v, q̈)
      contact_model_->calc(*d.contact, d.kinematics, lambda);
      rate = d.contact->rate;
      mpc::semi_implicit_euler(dt(), q, v, ddq, d.xnext.head(nq), d.xnext.segment(nq, nv));
    } else {
      const auto& ddq = multibody::aba(*model_, d.robot, q, v, u);
      rate.setZero();
      mpc::semi_implicit_euler(dt(), q, v, ddq, d.xnext.head(nq), d.xnext.segment(nq, nv));
    }
    d.xnext.tail(nc) = lambda + dt() * rate;  // eq. 24
    d.signals.value(Signal::q) = q;
    d.signals.value(Signal::v) = v;
    d.signals.value(Signal::tau) = u;
    d.signals.value(Signal::lambda) = lambda;
  }

  void calc_diff(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                 const Eigen::Ref<const VectorXd>& x,
                 const Eigen::Ref<const VectorXd>& /*u*/) const override {
    auto& d = static_cast<ForceFeedbackData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const int nc = contact_model_->dim();
    const auto lambda = x.tail(nc);
    auto& drate = d.signals.jacobian(Signal::lambda_rate);
    // calc ran at this (x, u) (the Dynamics contract, ocp/dynamics.hpp): its aba, the force it
    // applied and the contact kinematics are in d; the derivatives reuse them.
    if (!mode.active) {
      multibody::compute_aba_derivatives_after_aba(*model_, d.robot);
      d.ddq_dx.leftCols(nq) = d.robot.ddq_dq;
      d.ddq_dx.middleCols(nq, nv) = d.robot.ddq_dv;
      d.ddq_dx.rightCols(nc).setZero();
      mpc::semi_implicit_euler_derivatives(dt(), d.ddq_dx, d.robot.Minv, d.Fx, d.Fu);
      d.Fx.bottomRows(nc).setZero();
      d.Fx.bottomRightCorner(nc, nc).setIdentity();
      d.Fu.bottomRows(nc).setZero();
      drate.setZero();
      return;
    }
    // ∂q̈/∂q, ∂q̈/∂v with λ fixed in world axes; ∂q̈/∂τ = M⁻¹; ∂q̈/∂λ = M⁻¹Jᵀ (eq. 22).
    multibody::compute_aba_derivatives_after_aba(*model_, d.robot, d.force);
    d.ddq_dx.leftCols(nq) = d.robot.ddq_dq;
    d.ddq_dx.middleCols(nq, nv) = d.robot.ddq_dv;
    const auto& axes = contact_model_->contact().axes;
    for (int i = 0; i < nc; ++i) {
      d.ddq_dx.col(nq + nv + i) = d.robot.ddq_dforce.col(axes[static_cast<std::size_t>(i)]);
    }
    mpc::semi_implicit_euler_derivatives(dt(), d.ddq_dx, d.robot.Minv, d.Fx, d.Fu);
    // d.kinematics: the contact kinematics at (q, v, q̈) that calc computed.
    contact_model_->calc_diff(*d.contact, d.kinematics, lambda);
    const auto frame = contact_model_->contact().frame;
    multibody::frame_point_derivatives(*model_, d.robot, frame, d.dvel_dq, d.dacc_dq, d.dacc_dv);
    // Eq. 23 with the errata: p̈ = p̈(q, v, q̈) and q̈ = q̈(q, v, λ, τ), so λ̇'s total derivatives
    // get G ∂q̈/∂x with G = ∂λ̇/∂p̈ J; ∂q̈/∂τ = M⁻¹ gives ∂λ̇/∂τ = G M⁻¹.
    // The contact frame's LOCAL_WORLD_ALIGNED Jacobian, shared with the node's frame costs.
    const auto J = d.signals.frame_jacobian_lwa(frame).topRows<3>();
    const auto& c = *d.contact;
    set_product(c.drate_dacceleration, J, d.G);
    // Through q̈: [∂λ̇/∂q ∂λ̇/∂v ∂λ̇/∂λ] = G ∂q̈/∂x, ∂λ̇/∂τ = G M⁻¹; then the kinematic terms
    // (∂Δp/∂q = J, ∂ṗ/∂q, ∂ṗ/∂v = J, ∂p̈/∂q, ∂p̈/∂v) and ∂λ̇/∂λ of the model itself.
    auto drate_dq = drate.leftCols(nq);
    auto drate_dv = drate.middleCols(nq, nv);
    set_product(d.G, d.ddq_dx, drate.leftCols(nq + nv + nc));
    set_product(d.G, d.robot.Minv, d.GMinv);
    add_product(c.drate_ddeflection, J, drate_dq);
    add_product(c.drate_dvelocity, d.dvel_dq, drate_dq);
    add_product(c.drate_dacceleration, d.dacc_dq, drate_dq);
    add_product(c.drate_dvelocity, J, drate_dv);
    add_product(c.drate_dacceleration, d.dacc_dv, drate_dv);
    drate.middleCols(nq + nv, nc) += c.drate_dlambda;
    drate.rightCols(nv) = d.GMinv;
    // λ' = λ + Δt λ̇ (eq. 24).
    d.Fx.bottomRows(nc) = dt() * drate.leftCols(nq + nv + nc);
    d.Fx.bottomRightCorner(nc, nc).diagonal().array() += 1.0;
    d.Fu.bottomRows(nc) = dt() * d.GMinv;
  }

  // The terminal node (ocp/dynamics.hpp): only the Jacobian of the force rate λ̇ needs the
  // dynamics derivatives; calc's aba left the kinematics at (q, v) with the joint Jacobians
  // (multibody/aba.hpp), all that the frame costs read.
  void calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                          const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& u,
                          const ocp::DerivativeNeeds& needs) const override {
    if (needs.dense_jacobian(signal_layout())) calc_diff(data, mode, x, u);
  }

 private:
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
        multibody::update_frame_placement(*model_, d.robot, frame).translation - anchor;
    d.kinematics.velocity = multibody::frame_velocity(*model_, d.robot, frame, lwa).head<3>();
    d.kinematics.acceleration =
        multibody::frame_classical_acceleration(*model_, d.robot, frame, lwa);
  }

  std::shared_ptr<const multibody::Model> model_;
  std::unique_ptr<mpc::ContactModel> contact_model_;
};

class ForceFeedback final : public mpc::Formulation {
 public:
  ForceFeedback(const mpc::FormulationContext& context,
                std::shared_ptr<const ForceFeedbackDynamics> dyn)
      : Formulation(context, dyn->state_ptr(), dyn) {}

  [[nodiscard]] std::string_view name() const override { return "force_feedback"; }

  void measurement_to_state(mpc::FormulationData& /*data*/, const mpc::Measurement& m,
                            const ocp::ContactMode& contact,
                            Eigen::Ref<VectorXd> x0) const override {
    const int nq = state()->nq();
    const int nv = state()->nv();
    x0.head(nq) = m.q;
    x0.segment(nq, nv) = m.v;
    for (int i = 0; i < this->contact().naxes; ++i) {
      const int a = this->contact().axes[static_cast<std::size_t>(i)];
      x0[nq + nv + i] = contact.active ? m.force[a] : 0.0;
    }
  }

  void initial_control(mpc::FormulationData& data, const Eigen::Ref<const VectorXd>& x,
                       const ocp::ContactMode& contact, const Eigen::Vector3d& /*force*/,
                       Eigen::Ref<VectorXd> u) const override {
    const int nq = state()->nq();
    const int nv = state()->nv();
    multibody::ExternalForce f{this->contact().frame,
                               multibody::ReferenceFrame::local_world_aligned,
                               multibody::Force::Zero()};
    if (contact.active) {
      for (int i = 0; i < this->contact().naxes; ++i) {
        f.wrench[this->contact().axes[static_cast<std::size_t>(i)]] = x[nq + nv + i];
      }
    }
    u = multibody::static_torque(model(), data.robot, x.head(nq), f);
  }

  void command(mpc::FormulationData& /*data*/, std::span<const VectorXd> /*xs*/,
               std::span<const VectorXd> us, const mpc::Measurement& /*measurement*/,
               Eigen::Ref<VectorXd> tau) const override {
    tau = us.front();
  }
};

Result<std::unique_ptr<mpc::Formulation>> make_force_feedback(
    const mpc::FormulationContext& context, const ConfigView& controller) {
  auto contact = controller.table("contact");
  if (!contact) return std::unexpected(std::move(contact.error()));
  auto axes = mpc::read_contact_axes(*contact, context.contact_frame);
  if (!axes) return std::unexpected(std::move(axes.error()));
  auto model_name = contact->get_string("model", "linear");
  if (!model_name) return std::unexpected(std::move(model_name.error()));
  auto model = context.registry.get().create<mpc::ContactModel>(
      *model_name, mpc::ContactModelContext{*axes}, *contact);
  if (!model) return std::unexpected(contact->locate(std::move(model.error()), "model"));
  if ((*model)->dim() != axes->naxes) {
    return std::unexpected(
        contact->error("model", "the contact model's dimension does not match `axes`"));
  }
  if (auto done = contact->finish(); !done) return std::unexpected(std::move(done.error()));
  auto dynamics =
      std::make_shared<const ForceFeedbackDynamics>(context.model, std::move(*model), context.dt);
  return std::make_unique<ForceFeedback>(context, std::move(dynamics));
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("force_feedback", make_force_feedback);
  registry.add<mpc::ContactModel>("linear", mpc::LinearContactModel::create);
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
