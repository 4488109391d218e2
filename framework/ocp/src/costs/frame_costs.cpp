#include "ffmpc/ocp/costs/frame_costs.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "ffmpc/multibody/frames.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/kinematics_derivatives.hpp"

namespace ffmpc::ocp {

namespace {

// Frame Jacobians (6 x nv) and, for the rotation, log3 of the relative rotation.
struct FrameCostData final : CostData {
  FrameCostData(const Cost& cost, const SignalLayout& layout, int nv)
      : CostData(cost, layout),
        J(multibody::Matrix6X::Zero(6, nv)),
        dJ(multibody::Matrix6X::Zero(6, nv)),
        Jr(Eigen::MatrixXd::Zero(cost.nr(), nv)) {}
  multibody::Matrix6X J;   // frame Jacobian, or d(velocity)/dq
  multibody::Matrix6X dJ;  // d(velocity)/dv
  Eigen::MatrixXd Jr;      // dr/dq
  Eigen::Matrix3d relative = Eigen::Matrix3d::Identity();
};

int nv_of(const SignalLayout& layout) {
  return layout[Signal::q].dim;
}

Status require_kinematic(const SignalLayout& layout, std::string_view who, bool velocity) {
  if (Status ok = require_signal(layout, Signal::q, who); !ok) return ok;
  if (velocity) return require_signal(layout, Signal::v, who);
  return {};
}

}  // namespace

Eigen::Vector3d log3(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double theta = std::acos(c);
  const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (theta < 1e-6) return 0.5 * (1.0 + theta * theta / 6.0) * vee;
  if (theta < std::numbers::pi - 1e-4) return theta / (2.0 * std::sin(theta)) * vee;
  // Near pi, sin(theta) vanishes: take the axis from the symmetric part, R + R^T = 2 c I +
  // 2 (1 - c) a a^T, and its sign from the antisymmetric part.
  const Eigen::Matrix3d S = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  int i = 0;
  S.diagonal().maxCoeff(&i);
  Eigen::Vector3d axis = S.col(i) / std::sqrt(std::max(S(i, i) * (1.0 - c), 1e-300));
  axis.normalize();
  if (axis.dot(vee) < 0.0) axis = -axis;
  return theta * axis;
}

Eigen::Matrix3d jlog3(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d W = multibody::skew(omega);
  double k;  // 1/theta^2 - (1 + cos) / (2 theta sin), 1/12 at 0
  if (theta < 1e-4) {
    k = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    k = 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Eigen::Matrix3d::Identity() + 0.5 * W + k * W * W;
}

// ---------------------------------------------------------------------------------------------

FramePlacementCost::FramePlacementCost(multibody::FrameId frame, int reference_size,
                                       std::string_view who)
    : Cost(3, reference_size), frame_(frame), who_(who) {}

Status FramePlacementCost::check(const SignalLayout& layout) const {
  return require_kinematic(layout, who_, false);
}

std::unique_ptr<CostData> FramePlacementCost::make_data(const SignalLayout& layout) const {
  return std::make_unique<FrameCostData>(*this, layout, nv_of(layout));
}

void FramePlacementCost::set_q_jacobian(CostData& data, const Signals& signals,
                                        const Eigen::Ref<const Eigen::MatrixXd>& dr_dq) {
  const SignalLayout& layout = signals.layout();
  if (disjoint_selections(layout, {Signal::q})) {
    data.R.middleCols(layout[Signal::q].offset, dr_dq.cols()) = dr_dq;
  } else {
    data.R.setZero();
    signals.chain(Signal::q, dr_dq, data.R);
  }
  data.col_begin = signals.col_begin(Signal::q);
  data.col_end = signals.col_end(Signal::q);
}

// ---------------------------------------------------------------------------------------------

FrameTranslation::FrameTranslation(multibody::FrameId frame)
    : FramePlacementCost(frame, 3, "the frame translation cost") {}

void FrameTranslation::calc(CostData& data, const Signals& signals) const {
  assert(signals.model != nullptr && signals.kinematics != nullptr);
  const multibody::SE3& M =
      multibody::update_frame_placement(*signals.model, *signals.kinematics, frame());
  data.r.head<3>() = M.translation - reference().head<3>();
}

void FrameTranslation::calc_diff(CostData& data, const Signals& signals) const {
  // dp/dq = the linear rows of the LOCAL_WORLD_ALIGNED Jacobian (the node's shared one).
  set_q_jacobian(data, signals, signals.frame_jacobian_lwa(frame()).topRows<3>());
}

std::unique_ptr<Cost> FrameTranslation::clone() const {
  return std::make_unique<FrameTranslation>(*this);
}

// ---------------------------------------------------------------------------------------------

FrameRotation::FrameRotation(multibody::FrameId frame)
    : FramePlacementCost(frame, 9, "the frame rotation cost") {
  set_rotation_reference(Eigen::Matrix3d::Identity());
}

void FrameRotation::set_rotation_reference(const Eigen::Matrix3d& R_bar) {
  set_reference(Eigen::Map<const Eigen::VectorXd>(R_bar.data(), 9));
}

void FrameRotation::calc(CostData& data, const Signals& signals) const {
  auto& d = static_cast<FrameCostData&>(data);
  const multibody::SE3& M =
      multibody::update_frame_placement(*signals.model, *signals.kinematics, frame());
  const Eigen::Map<const Eigen::Matrix3d> R_bar(reference().data());
  d.relative.noalias() = R_bar.transpose() * M.rotation;
  d.r.head<3>() = log3(d.relative);
}

void FrameRotation::calc_diff(CostData& data, const Signals& signals) const {
  auto& d = static_cast<FrameCostData&>(data);
  // R(q + dq) = R(q) exp(J_local,angular dq): dr/dq = jlog3(r) J_local,angular, and the LOCAL
  // angular rows are Rᵀ times the LOCAL_WORLD_ALIGNED ones (the node's shared Jacobian).
  const multibody::Matrix6X& J = signals.frame_jacobian_lwa(frame());
  const Eigen::Matrix3d& rotation =
      multibody::update_frame_placement(*signals.model, *signals.kinematics, frame()).rotation;
  const Eigen::Vector3d r = d.r.head<3>();
  const Eigen::Matrix3d A = jlog3(r) * rotation.transpose();
  d.Jr.noalias() = A * J.bottomRows<3>();
  set_q_jacobian(d, signals, d.Jr);
}

std::unique_ptr<Cost> FrameRotation::clone() const {
  return std::make_unique<FrameRotation>(*this);
}

// ---------------------------------------------------------------------------------------------

FrameVelocity::FrameVelocity(multibody::FrameId frame, multibody::ReferenceFrame reference)
    : Cost(6, 6), frame_(frame), rf_(reference) {}

Status FrameVelocity::check(const SignalLayout& layout) const {
  return require_kinematic(layout, "the frame velocity cost", true);
}

std::unique_ptr<CostData> FrameVelocity::make_data(const SignalLayout& layout) const {
  return std::make_unique<FrameCostData>(*this, layout, nv_of(layout));
}

void FrameVelocity::calc(CostData& data, const Signals& signals) const {
  const multibody::Motion v =
      multibody::frame_velocity(*signals.model, *signals.kinematics, frame_, rf_);
  data.r.head<6>() = v - reference().head<6>();
}

void FrameVelocity::calc_diff(CostData& data, const Signals& signals) const {
  auto& d = static_cast<FrameCostData&>(data);
  multibody::frame_velocity_derivatives(*signals.model, *signals.kinematics, frame_, rf_, d.J,
                                        d.dJ);
  const SignalLayout& layout = signals.layout();
  if (disjoint_selections(layout, {Signal::q, Signal::v})) {
    d.R.middleCols(layout[Signal::q].offset, d.J.cols()) = d.J;
    d.R.middleCols(layout[Signal::v].offset, d.dJ.cols()) = d.dJ;
  } else {
    d.R.setZero();
    signals.chain(Signal::q, d.J, d.R);
    signals.chain(Signal::v, d.dJ, d.R);
  }
  d.col_begin = std::min(signals.col_begin(Signal::q), signals.col_begin(Signal::v));
  d.col_end = std::max(signals.col_end(Signal::q), signals.col_end(Signal::v));
}

std::unique_ptr<Cost> FrameVelocity::clone() const {
  return std::make_unique<FrameVelocity>(*this);
}

}  // namespace ffmpc::ocp
