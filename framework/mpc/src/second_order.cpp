#include "ffmpc/mpc/second_order.hpp"

#include <cstddef>
#include <utility>

#include "ffmpc/mpc/semi_implicit_euler.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/static_torque.hpp"

namespace ffmpc::mpc {
namespace {

using ocp::Signal;
using ocp::SignalShape;

int block_size(StateBlock block, const multibody::Model& model, const ocp::ContactFrame& contact) {
  switch (block) {
    case StateBlock::torque: return model.nv;
    case StateBlock::force: return contact.naxes;
    case StateBlock::none: break;
  }
  return 0;
}

std::shared_ptr<const ocp::State> second_order_state(const multibody::Model& model,
                                                     StateBlock block,
                                                     const ocp::ContactFrame& contact) {
  const int ns = block_size(block, model, contact);
  return std::make_shared<ocp::State>(ocp::StateLayout{model.nq, model.nv,
                                                       block == StateBlock::torque ? ns : 0,
                                                       block == StateBlock::force ? ns : 0});
}

// The table of ocp/signals.hpp: q, v and s are slices of x, u is τ or w, the rest is dense.
ocp::SignalLayout second_order_layout(const multibody::Model& model, StateBlock block,
                                      const ocp::ContactFrame& contact,
                                      std::initializer_list<DenseSignal> dense) {
  const int nq = model.nq;
  const int nv = model.nv;
  ocp::SignalLayout layout;
  layout.ndx = nq + nv + block_size(block, model, contact);
  layout.nu = nv;
  layout[Signal::q] = SignalShape::selection(nq, 0);
  layout[Signal::v] = SignalShape::selection(nv, nq);
  if (block == StateBlock::torque) {
    layout[Signal::tau] = SignalShape::selection(nv, nq + nv);
    layout[Signal::w] = SignalShape::selection(nv, layout.ndx);
  } else {
    layout[Signal::tau] = SignalShape::selection(nv, layout.ndx);
  }
  if (block == StateBlock::force) {
    layout[Signal::lambda] = SignalShape::selection(contact.naxes, nq + nv);
  }
  for (const DenseSignal& s : dense) {
    layout[s.signal] =
        SignalShape::dense(contact.naxes, 0, s.depends_on_u ? layout.nz() : layout.ndx);
  }
  layout.contact = contact;
  return layout;
}

}  // namespace

SecondOrderData::SecondOrderData(const ocp::Dynamics& dynamics, const multibody::Model& model)
    : DynamicsData(dynamics),
      robot(model),
      ddq_dx(Eigen::MatrixXd::Zero(model.nv, dynamics.ndx())) {}

SecondOrderDynamics::SecondOrderDynamics(std::shared_ptr<const multibody::Model> model,
                                         StateBlock block, const ocp::ContactFrame& contact,
                                         std::initializer_list<DenseSignal> dense, double dt)
    : Dynamics(second_order_state(*model, block, contact), model->nv, dt,
               second_order_layout(*model, block, contact, dense)),
      model_(std::move(model)),
      block_(block) {}

std::unique_ptr<ocp::DynamicsData> SecondOrderDynamics::make_data() const {
  std::unique_ptr<SecondOrderData> d = create_data();
  d->signals.model = model_.get();
  d->signals.kinematics = &d->robot;
  return d;
}

void SecondOrderDynamics::calc(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                               const VectorRef& x, const VectorRef& u) const {
  auto& d = static_cast<SecondOrderData&>(data);
  const int nq = state().nq();
  const int nv = state().nv();
  const auto q = x.head(nq);
  const auto v = x.segment(nq, nv);
  const Eigen::VectorXd& ddq = step(d, mode, q, v, x.tail(ns()), u, d.xnext.tail(ns()));
  semi_implicit_euler(dt(), q, v, ddq, d.xnext.head(nq), d.xnext.segment(nq, nv));
  const ocp::SignalLayout& layout = signal_layout();
  for (std::size_t i = 0; i < ocp::kSignalCount; ++i) {
    const ocp::SignalShape& shape = layout.shapes[i];
    if (shape.structure != ocp::SignalStructure::selection) continue;
    auto& value = d.signals.value(static_cast<Signal>(i));
    if (shape.offset < layout.ndx) {
      value = x.segment(shape.offset, shape.dim);
    } else {
      value = u.segment(shape.offset - layout.ndx, shape.dim);
    }
  }
}

void SecondOrderDynamics::calc_diff(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                                    const VectorRef& x, const VectorRef& u) const {
  auto& d = static_cast<SecondOrderData&>(data);
  const int nq = state().nq();
  const int nv = state().nv();
  const AccelerationDerivatives a = acceleration_derivatives(
      d, mode, x.head(nq), x.segment(nq, nv), x.tail(ns()), u, d.ddq_dx.rightCols(ns()));
  d.ddq_dx.leftCols(nq) = a.ddq_dq;
  d.ddq_dx.middleCols(nq, nv) = a.ddq_dv;
  semi_implicit_euler_derivatives(dt(), d.ddq_dx, a.ddq_du, d.Fx, d.Fu);
  state_block_derivatives(d, mode, x, u);
}

void SecondOrderDynamics::calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                                             const VectorRef& x, const VectorRef& u,
                                             const ocp::DerivativeNeeds& needs) const {
  if (needs.dense_jacobian(signal_layout())) {
    calc_diff(data, mode, x, u);
  } else if (needs.kinematics) {
    multibody::compute_joint_jacobians(*model_, static_cast<SecondOrderData&>(data).robot,
                                       x.head(state().nq()));
  }
}

void SecondOrderDynamics::state_block_derivatives(SecondOrderData& /*data*/,
                                                  const ocp::ContactMode& /*mode*/,
                                                  const VectorRef& /*x*/,
                                                  const VectorRef& /*u*/) const {}

SecondOrderFormulation::SecondOrderFormulation(const FormulationContext& context,
                                               std::shared_ptr<const SecondOrderDynamics> dynamics,
                                               std::string_view name)
    : Formulation(context, dynamics->state_ptr(), dynamics),
      second_order_(std::move(dynamics)),
      name_(name) {}

void SecondOrderFormulation::measurement_to_state(FormulationData& /*data*/, const Measurement& m,
                                                  const ocp::ContactMode& contact,
                                                  Eigen::Ref<Eigen::VectorXd> x0) const {
  const int nq = state()->nq();
  const int nv = state()->nv();
  x0.head(nq) = m.q;
  x0.segment(nq, nv) = m.v;
  switch (second_order_->block()) {
    case StateBlock::torque: x0.tail(nv) = m.tau; break;
    case StateBlock::force:
      for (int i = 0; i < this->contact().naxes; ++i) {
        const int a = this->contact().axes[static_cast<std::size_t>(i)];
        x0[nq + nv + i] = contact.active ? m.force[a] : 0.0;
      }
      break;
    case StateBlock::none: break;
  }
}

void SecondOrderFormulation::initial_control(FormulationData& data,
                                             const Eigen::Ref<const Eigen::VectorXd>& x,
                                             const ocp::ContactMode& contact,
                                             const Eigen::Vector3d& force,
                                             Eigen::Ref<Eigen::VectorXd> u) const {
  const int nq = state()->nq();
  const ocp::ContactFrame& frame = this->contact();
  multibody::ExternalForce f{frame.frame, multibody::ReferenceFrame::local_world_aligned,
                             multibody::Force::Zero()};
  if (contact.active) {
    const bool force_state = second_order_->block() == StateBlock::force;
    for (int i = 0; i < frame.naxes; ++i) {
      const int a = frame.axes[static_cast<std::size_t>(i)];
      f.wrench[a] = force_state ? x[nq + state()->nv() + i] : force[a];
    }
  }
  u = multibody::static_torque(model(), data.robot, x.head(nq), f);
}

void SecondOrderFormulation::command(FormulationData& /*data*/,
                                     std::span<const Eigen::VectorXd> /*xs*/,
                                     std::span<const Eigen::VectorXd> us,
                                     const Measurement& /*measurement*/,
                                     Eigen::Ref<Eigen::VectorXd> tau) const {
  tau = us.front();
}

}  // namespace ffmpc::mpc
