#pragma once
// The test model and the controller rule shared by transport_peer and the tests.

#include "ffmpc/transport/messages.hpp"

namespace ffmpc::transport {

inline RobotDims test_dims() {
  return RobotDims{.nq = 7, .nv = 7, .nu = 7, .n_force = 3};
}

// A deterministic state for step k.
inline RobotState test_state(const RobotDims& d, long k) {
  RobotState s;
  s.stamp_ns = k * 1'000'000;
  s.q = Eigen::VectorXd::LinSpaced(d.nq, 0.1, 0.7) * (1.0 + 1e-3 * static_cast<double>(k));
  s.v = Eigen::VectorXd::Constant(d.nv, 0.01 * static_cast<double>(k % 17));
  s.tau = Eigen::VectorXd::Constant(d.nv, 0.5);
  s.contact_force.setZero(d.n_force);
  s.contact_force[2] = 50.0 + static_cast<double>(k % 5);
  return s;
}

// tau_ff = -q; K0 = [-I, -I] on x = (q, v) about x0* = (q, v).
inline void answer_state(const RobotState& s, JointCommand& c) {
  const auto nq = s.q.size();
  const auto nv = s.v.size();
  c.state_seq = s.seq;
  c.tau_ff = -s.q;
  c.feedback = FeedbackState::q_v;
  c.gain.setZero(nv, nq + nv);
  c.gain.leftCols(nq).diagonal().setConstant(-1.0);
  c.gain.rightCols(nv).diagonal().setConstant(-1.0);
  c.x_ref.resize(nq + nv);
  c.x_ref << s.q, s.v;
}

}  // namespace ffmpc::transport
