#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"

#include <algorithm>
#include <cassert>
#include <string>
#include <utility>
#include <vector>

#include "ffmpc/multibody/data.hpp"

namespace ffmpc::ocp {

namespace {

using multibody::Vector3;

// Per-joint terms of tau_g(q, lambda) on the kinematics the dynamics computed (data.oMi), all in
// the world frame at the world origin (index = joint id, 0 is the universe and unused).
struct StaticTorqueData final : CostData {
  StaticTorqueData(const Cost& cost, const SignalLayout& layout, const multibody::Model& model)
      : CostData(cost, layout),
        contact(layout.contact),
        has_force(layout.has(Signal::lambda)),
        s(model.njoints(), Vector3::Zero()),
        omega(model.njoints(), Vector3::Zero()),
        mass(model.njoints(), 0.0),
        h(model.njoints(), Vector3::Zero()),
        F_lin(model.njoints(), Vector3::Zero()),
        F_ang(model.njoints(), Vector3::Zero()),
        e(model.njoints(), Vector3::Zero()),
        tau(Eigen::VectorXd::Zero(model.nv)),
        dr_dq(Eigen::MatrixXd::Zero(cost.nr(), model.nv)),
        dr_dlambda(Eigen::MatrixXd::Zero(cost.nr(), layout[Signal::lambda].dim)) {
    if (has_force) contact_joint = model.frames[contact.frame.value].parent.value;
  }
  ContactFrame contact;
  bool has_force;
  std::size_t contact_joint = 0;  // the joint whose body carries the contact frame
  // Joint i's world motion subspace S_i = (s_i, omega_i).
  std::vector<Vector3> s, omega;
  // Mass and first mass moment (sum of m c) of the subtree of i.
  std::vector<double> mass;
  std::vector<Vector3> h;
  // The force F_i transmitted by joint i (RNEA at v = 0, a = 0) and, per joint k, the change of
  // F_k's moment when q_k moves the subtree of k (see calc_diff).
  std::vector<Vector3> F_lin, F_ang, e;
  Vector3 p = Vector3::Zero();  // the contact point (world)
  Vector3 f = Vector3::Zero();  // the contact force and torque in LOCAL_WORLD_ALIGNED axes
  Vector3 t = Vector3::Zero();
  Eigen::VectorXd tau;  // tau_g(q, lambda)
  Eigen::MatrixXd dr_dq;
  Eigen::MatrixXd dr_dlambda;
};

// Whether joint a is an ancestor of joint b or b itself (joints are in depth-first order).
bool supports(const multibody::Model& model, std::size_t a, std::size_t b) {
  return a <= b && b < model.subtree_end[a];
}

// tau_g(q, lambda) = g(q) - J_c^T S lambda as a recursion over the subtrees: with the gravity
// acceleration gamma, the force through joint i is
//   F_i = (-M_i gamma, -h_i x gamma) - [c in subtree(i)] (f, t + p x f)
// (M_i, h_i: the subtree's mass and first moment; f, t: the contact wrench at the contact point
// p, fixed in LOCAL_WORLD_ALIGNED axes), and tau_i = S_i . F_i.
void compute_static_torque(const multibody::Model& model, const multibody::Data& kin,
                           StaticTorqueData& d, const Signals& signals) {
  const std::size_t nj = model.njoints();
  for (std::size_t i = 1; i < nj; ++i) {
    const multibody::Joint& joint = model.joints[i];
    const multibody::SE3& o = kin.oMi[i];
    Vector3 a;
    switch (joint.axis_kind) {
      case multibody::AxisKind::x: a = o.rotation.col(0); break;
      case multibody::AxisKind::y: a = o.rotation.col(1); break;
      case multibody::AxisKind::z: a = o.rotation.col(2); break;
      default: a.noalias() = o.rotation * joint.axis; break;
    }
    if (joint.type == multibody::JointType::prismatic) {
      d.s[i] = a;
      d.omega[i].setZero();
    } else {
      d.s[i] = o.translation.cross(a);
      d.omega[i] = a;
    }
    const multibody::Inertia& inertia = model.inertias[i];
    d.mass[i] = inertia.mass;
    d.h[i].noalias() = o.rotation * inertia.lever;
    d.h[i] += o.translation;
    d.h[i] *= inertia.mass;
  }
  for (std::size_t i = nj - 1; i > 0; --i) {
    const std::size_t parent = model.joints[i].parent.value;
    if (parent == 0) continue;
    d.mass[parent] += d.mass[i];
    d.h[parent] += d.h[i];
  }
  d.f.setZero();
  d.t.setZero();
  if (d.has_force) {
    const Eigen::VectorXd& lambda = signals.value(Signal::lambda);
    for (int j = 0; j < d.contact.naxes; ++j) {
      const int axis = d.contact.axes[static_cast<std::size_t>(j)];
      (axis < 3 ? d.f[axis] : d.t[axis - 3]) = lambda[j];
    }
    const multibody::Frame& frame = model.frames[d.contact.frame.value];
    d.p = kin.oMi[d.contact_joint].act_point(frame.placement.translation);
  }
  const Vector3& gamma = model.gravity;
  const Vector3 contact_moment = d.t + d.p.cross(d.f);
  for (std::size_t i = 1; i < nj; ++i) {
    d.F_lin[i] = -d.mass[i] * gamma;
    d.F_ang[i] = gamma.cross(d.h[i]);
    if (d.has_force && supports(model, i, d.contact_joint)) {
      d.F_lin[i] -= d.f;
      d.F_ang[i] -= contact_moment;
    }
    d.tau[static_cast<Eigen::Index>(i - 1)] = d.s[i].dot(d.F_lin[i]) + d.omega[i].dot(d.F_ang[i]);
  }
}

}  // namespace

StaticTorqueRegularisation::StaticTorqueRegularisation(
    std::shared_ptr<const multibody::Model> model, Signal signal)
    : Cost(model->nv, 0), model_(std::move(model)), signal_(signal) {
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
  if (std::cmp_not_equal(model_->njoints(), model_->nv + 1)) {
    return fail(ErrorKind::config, who +
                                       ": the robot model has a joint with other than one "
                                       "coordinate");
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
  assert(signals.kinematics != nullptr);
  compute_static_torque(*model_, *signals.kinematics, d, signals);
  d.r = signals.value(signal_) - d.tau;
}

// Moving q_k turns the subtree of k rigidly with the twist S_k = (s_k, omega_k): a point x moves
// by s_k + omega_k x x, a joint axis S_i of the subtree by S_k x S_i (motion cross product), the
// contact force keeps its LOCAL_WORLD_ALIGNED direction. Hence, with gamma fixed,
//   k a strict descendant of i:  d tau_i / d q_k = omega_i . e_k,
//     e_k = -(M_k s_k + omega_k x h_k) x gamma - [c in subtree(k)] (s_k + omega_k x p) x f,
//   k an ancestor of i or i:     d tau_i / d q_k = (S_k x S_i) . F_i + omega_i . e_ki,
//     e_ki = -(M_i s_k + omega_k x h_i) x gamma - [c in subtree(i)] (s_k + omega_k x p) x f,
//   otherwise 0; and d tau_i / d lambda_j = -(s_i + omega_i x p)_a for a force axis a (-omega_i
//   for a torque axis) when c is in the subtree of i: -J_c^T S.
void StaticTorqueRegularisation::calc_diff(CostData& data, const Signals& signals) const {
  auto& d = static_cast<StaticTorqueData&>(data);
  const multibody::Model& model = *model_;
  // calc at the same point (the Cost contract) left the per-joint terms in d.
  const std::size_t nj = model.njoints();
  const Vector3& gamma = model.gravity;
  const std::size_t c = d.contact_joint;
  for (std::size_t k = 1; k < nj; ++k) {
    d.e[k] = gamma.cross(d.mass[k] * d.s[k] + d.omega[k].cross(d.h[k]));
    if (d.has_force && supports(model, k, c)) {
      d.e[k] -= (d.s[k] + d.omega[k].cross(d.p)).cross(d.f);
    }
  }
  for (std::size_t i = 1; i < nj; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    // For k an ancestor of i or i, the triple products (a × b) · c = a · (b × c) split the
    // value into ω_k · A_i + s_k · B_i with, for g_i = ω_i × γ and t_i = f × ω_i,
    //   A_i = s_i × F_lin,i + ω_i × F_ang,i + h_i × g_i - [c in subtree(i)] p × t_i,
    //   B_i = ω_i × F_lin,i + M_i g_i - [c in subtree(i)] t_i.
    const Vector3 g = d.omega[i].cross(gamma);
    Vector3 A = d.s[i].cross(d.F_lin[i]) + d.omega[i].cross(d.F_ang[i]) + d.h[i].cross(g);
    Vector3 B = d.omega[i].cross(d.F_lin[i]) + d.mass[i] * g;
    if (d.has_force && supports(model, i, c)) {
      const Vector3 t = d.f.cross(d.omega[i]);
      A -= d.p.cross(t);
      B -= t;
    }
    for (std::size_t k = 1; k < nj; ++k) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      double value = 0.0;
      if (supports(model, k, i)) {
        value = d.omega[k].dot(A) + d.s[k].dot(B);
      } else if (supports(model, i, k)) {
        value = d.omega[i].dot(d.e[k]);
      }
      d.dr_dq(ci, ck) = -value;
    }
  }
  if (d.has_force) {
    // dr/dlambda = -d tau_g / d lambda = J_c^T S.
    d.dr_dlambda.setZero();
    for (int j = 0; j < d.contact.naxes; ++j) {
      const int axis = d.contact.axes[static_cast<std::size_t>(j)];
      for (std::size_t i = c; i > 0; i = model.joints[i].parent.value) {
        const auto ci = static_cast<Eigen::Index>(i - 1);
        d.dr_dlambda(ci, j) =
            axis < 3 ? (d.s[i] + d.omega[i].cross(d.p))[axis] : d.omega[i][axis - 3];
      }
    }
  }
  const SignalLayout& layout = signals.layout();
  const bool in_place = d.has_force
                            ? disjoint_selections(layout, {signal_, Signal::q, Signal::lambda})
                            : disjoint_selections(layout, {signal_, Signal::q});
  if (in_place) {
    d.R.middleCols(layout[signal_].offset, nr()).setIdentity();
    d.R.middleCols(layout[Signal::q].offset, d.dr_dq.cols()) = d.dr_dq;
    if (d.has_force) {
      d.R.middleCols(layout[Signal::lambda].offset, d.dr_dlambda.cols()) = d.dr_dlambda;
    }
  } else {
    d.R.setZero();
    signals.chain_identity(signal_, 1.0, d.R);
    signals.chain(Signal::q, d.dr_dq, d.R);
    if (d.has_force) signals.chain(Signal::lambda, d.dr_dlambda, d.R);
  }
  d.col_begin = 0;
  d.col_end = signals.layout().nz();
  // R = [I on the torque signal's columns] + [the q (and lambda) columns]: declare the identity
  // block when the signal is a selection disjoint from the q and lambda columns, and the q and
  // lambda spans apart (in force_feedback the v columns between them are zero).
  const SignalShape& shape = signals.layout()[signal_];
  d.clear_columns();
  d.add_dense_columns(signals.col_begin(Signal::q), signals.col_end(Signal::q));
  if (d.has_force) {
    d.add_dense_columns(signals.col_begin(Signal::lambda), signals.col_end(Signal::lambda));
  }
  const auto dense = d.dense_spans();
  const bool disjoint = std::ranges::all_of(dense, [&](const CostData::ColumnSpan& span) {
    return span.end <= shape.offset || shape.offset + nr() <= span.begin;
  });
  if (shape.structure == SignalStructure::selection && disjoint) {
    d.declare_identity(shape.offset);
  } else {
    d.add_dense_columns(signals.col_begin(signal_), signals.col_end(signal_));
  }
}

std::unique_ptr<Cost> StaticTorqueRegularisation::clone() const {
  return std::make_unique<StaticTorqueRegularisation>(*this);
}

}  // namespace ffmpc::ocp
