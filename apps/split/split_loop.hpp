#pragma once
// The closed loop of `ffmpc run` split over two processes (`ffmpc plant`, `ffmpc controller`)
// that talk over Cyclone DDS (framework/transport). Both build the whole Experiment from the same
// config; each drives its half with the same calls, in the same order, as Experiment::run:
//   controller: start(m0) once, then per plant cycle i: observe(m_i); plan(i / rate) when
//               i % plan_divider == 0; command(m_i) -> tau_i;
//   plant:      step(tau_i), one log row and one metrics sample per cycle.
// In lockstep every state is delivered (reliable, keep-all) and answered before the plant steps,
// so the split run is the in-process run. In realtime the plant steps on its own clock and the
// controller plans from the states that arrived (their mean, or the newest, as configured).
#include <string>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::app {

struct SplitSettings {
  transport::TransportSettings transport;
  double safe_damping = 2.0;      // N m s/rad: the plant's safe torque is g(q) - safe_damping v
  double connect_timeout_s = 30;  // waiting for the other side
};

// The [transport] table (optional: every key has a default) plus `safe_damping` and
// `connect_timeout_s`; `mode`, when not empty, overrides transport.mode.
[[nodiscard]] Result<SplitSettings> read_split_settings(const ConfigView& root,
                                                        const std::string& mode);

[[nodiscard]] transport::RobotDims robot_dims(const experiment::Experiment& e);

// The controller's view of a received state (no copies).
[[nodiscard]] inline mpc::Measurement to_mpc(const transport::RobotState& s) {
  return mpc::Measurement{s.q, s.v, s.tau, Eigen::Vector3d(s.contact_force.head<3>())};
}

}  // namespace ffmpc::app
