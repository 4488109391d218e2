#include "ffmpc/transport/messages.hpp"

#include <fmt/format.h>

#include <bit>
#include <cassert>

#include "ffmpc/transport/log.hpp"

namespace ffmpc::transport {

std::string_view to_string(NodeRole role) {
  switch (role) {
    case NodeRole::plant: return "plant";
    case NodeRole::controller: return "controller";
  }
  return "?";
}

std::string_view to_string(NodeStatus status) {
  switch (status) {
    case NodeStatus::starting: return "starting";
    case NodeStatus::running: return "running";
    case NodeStatus::safe_mode: return "safe_mode";
    case NodeStatus::stopping: return "stopping";
  }
  return "?";
}

std::string_view to_string(FeedbackState feedback) {
  switch (feedback) {
    case FeedbackState::none: return "none";
    case FeedbackState::q_v: return "q_v";
    case FeedbackState::q_v_tau: return "q_v_tau";
    case FeedbackState::q_v_force: return "q_v_force";
  }
  return "?";
}

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::good: return "good";
    case PlanStatus::fallback: return "fallback";
    case PlanStatus::safe_hold: return "safe_hold";
  }
  return "?";
}

std::string_view to_string(RejectReason reason) {
  switch (reason) {
    case RejectReason::version: return "version";
    case RejectReason::size: return "size";
    case RejectReason::non_finite: return "non_finite";
    case RejectReason::seq: return "seq";
    case RejectReason::stale: return "stale";
    case RejectReason::value: return "value";
    case RejectReason::unpublished_state: return "unpublished_state";
  }
  return "?";
}

int force_axis_count(std::uint8_t force_axes) {
  return std::popcount(unsigned{force_axes & 7u});
}

int feedback_state_size(const RobotDims& dims, FeedbackState feedback, std::uint8_t force_axes) {
  switch (feedback) {
    case FeedbackState::none: return 0;
    case FeedbackState::q_v: return dims.nq + dims.nv;
    case FeedbackState::q_v_tau: return dims.nq + 2 * dims.nv;
    case FeedbackState::q_v_force: return dims.nq + dims.nv + force_axis_count(force_axes);
  }
  return 0;
}

void feedback_state(const RobotState& s, FeedbackState feedback, std::uint8_t force_axes,
                    Eigen::Ref<Eigen::VectorXd> x) {
  const auto nq = s.q.size();
  const auto nv = s.v.size();
  x.head(nq) = s.q;
  x.segment(nq, nv) = s.v;
  if (feedback == FeedbackState::q_v_tau) {
    x.segment(nq + nv, s.tau.size()) = s.tau;
  } else if (feedback == FeedbackState::q_v_force) {
    Eigen::Index k = nq + nv;
    for (int axis = 0; axis < 3; ++axis) {
      if (force_axes & (1u << axis)) x[k++] = s.contact_force[axis];
    }
  }
}

void command_torque(const JointCommand& c, const RobotState& measured, Eigen::VectorXd& x_scratch,
                    Eigen::Ref<Eigen::VectorXd> tau) {
  assert(tau.size() == c.tau_ff.size());
  tau = c.tau_ff;
  if (c.feedback == FeedbackState::none) return;
  assert(c.gain.cols() == c.x_ref.size() && c.gain.rows() == c.tau_ff.size());
  x_scratch.resize(c.x_ref.size());
  feedback_state(measured, c.feedback, c.force_axes, x_scratch);
  x_scratch -= c.x_ref;
  tau.noalias() += c.gain * x_scratch;
}

LogSink core_log(std::string name) {
  return [name = std::move(name)](LogLevel level, std::string_view line) {
    log_message(level, "[{}] {}", name, line);
  };
}

}  // namespace ffmpc::transport
