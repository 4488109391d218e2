#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"

#include <cassert>
#include <string>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/static_torque.hpp"

namespace ffmpc::ocp {

namespace {

struct StaticTorqueData final : CostData {
  StaticTorqueData(const Cost& cost, const SignalLayout& layout, const multibody::Model& model)
      : CostData(cost, layout),
        data(model),
        contact(layout.contact),
        has_force(layout.has(Signal::lambda)),
        Jc(multibody::Matrix6X::Zero(6, static_cast<Eigen::Index>(model.nv))),
        dr_dq(Eigen::MatrixXd::Zero(cost.nr(), static_cast<Eigen::Index>(model.nv))),
        dr_dlambda(Eigen::MatrixXd::Zero(cost.nr(), layout[Signal::lambda].dim)) {
    force.frame = contact.frame;
    force.reference = multibody::ReferenceFrame::local_world_aligned;
  }
  multibody::Data data;
  ContactFrame contact;
  bool has_force;
  multibody::ExternalForce force;
  multibody::Matrix6X Jc;
  Eigen::MatrixXd dr_dq;
  Eigen::MatrixXd dr_dlambda;
};

// The contact wrench of lambda: its components on the contact's LOCAL_WORLD_ALIGNED axes.
void set_wrench(StaticTorqueData& d, const Signals& signals) {
  d.force.wrench.setZero();
  if (!d.has_force) return;
  const Eigen::VectorXd& lambda = signals.value(Signal::lambda);
  for (int j = 0; j < d.contact.naxes; ++j) {
    d.force.wrench[d.contact.axes[static_cast<std::size_t>(j)]] = lambda[j];
  }
}

}  // namespace

StaticTorqueRegularisation::StaticTorqueRegularisation(
    std::shared_ptr<const multibody::Model> model, Signal signal)
    : Cost(static_cast<int>(model->nv), 0), model_(std::move(model)), signal_(signal) {
  assert(signal == Signal::tau || signal == Signal::w);
}

Status StaticTorqueRegularisation::check(const SignalLayout& layout) const {
  const std::string who =
      std::string("the regularisation of ") + to_string(signal_) + " around the static torque";
  if (Status ok = require_signal(layout, signal_, who); !ok) return ok;
  if (Status ok = require_signal(layout, Signal::q, who); !ok) return ok;
  if (layout[signal_].dim != nr() || layout[Signal::q].dim != nr()) {
    return fail(ErrorKind::config, who + ": the robot model has nv = " + std::to_string(nr()) +
                                       ", the formulation's signals do not match it");
  }
  if (layout.has(Signal::lambda) && layout.contact.naxes != layout[Signal::lambda].dim) {
    return fail(ErrorKind::config, who + ": the formulation's contact axes do not match lambda");
  }
  return {};
}

std::unique_ptr<CostData> StaticTorqueRegularisation::make_data(const SignalLayout& layout) const {
  return std::make_unique<StaticTorqueData>(*this, layout, *model_);
}

void StaticTorqueRegularisation::calc(CostData& data, const Signals& signals) const {
  auto& d = static_cast<StaticTorqueData&>(data);
  set_wrench(d, signals);
  multibody::static_torque(*model_, d.data, signals.value(Signal::q), d.force);
  d.r = signals.value(signal_) - d.data.tau;
}

void StaticTorqueRegularisation::calc_diff(CostData& data, const Signals& signals) const {
  auto& d = static_cast<StaticTorqueData&>(data);
  set_wrench(d, signals);
  multibody::compute_static_torque_derivatives(*model_, d.data, signals.value(Signal::q), d.force);
  d.R.setZero();
  signals.chain_identity(signal_, 1.0, d.R);
  d.dr_dq = -d.data.dtau_dq;
  signals.chain(Signal::q, d.dr_dq, d.R);
  if (d.has_force) {
    // d tau_g / d lambda = -J_c^T S, so dr/dlambda = +J_c^T S.
    multibody::frame_jacobian(*model_, d.data, d.contact.frame,
                              multibody::ReferenceFrame::local_world_aligned, d.Jc);
    for (int j = 0; j < d.contact.naxes; ++j) {
      d.dr_dlambda.col(j) = d.Jc.row(d.contact.axes[static_cast<std::size_t>(j)]).transpose();
    }
    signals.chain(Signal::lambda, d.dr_dlambda, d.R);
  }
  d.col_begin = 0;
  d.col_end = signals.layout().nz();
}

std::unique_ptr<Cost> StaticTorqueRegularisation::clone() const {
  return std::make_unique<StaticTorqueRegularisation>(*this);
}

}  // namespace ffmpc::ocp
