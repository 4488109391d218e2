#pragma once
// The nodes' simple constraints of a formulation from [controller.constraints] (all off by
// default):
//   torque           = false   joint torque limits |tau| <= torque_limit on every signal that is
//                              a joint torque: tau (u of classical and force_feedback, the state
//                              block of torque_feedback) and w (torque_feedback's u)
//   torque_limit     = [...]   N m per joint (size nv); default: the URDF's effort limits (a joint
//                              without one is not bounded)
//   normal_force     = false   force_feedback: lambda_z >= normal_force_min (the soft contact can
//                              only push)
//   normal_force_min = 0.0     N
//   friction_cone    = 0.0     force_feedback with axes = "xyz": mu lambda_z >= |lambda_xy| with
//                              mu = this value; 0 is off
// The solver (controller.solver = "csqp") enforces them on every node (state bounds on x_1..x_N).
// A constraint the formulation cannot express (normal_force without a force state) is an error at
// its key.
#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/ocp/constraints.hpp"

namespace ffmpc::mpc {

// The declaration of its keys.
[[nodiscard]] KeyList constraint_keys();
[[nodiscard]] Result<ocp::NodeConstraints> read_constraints(const ConfigView& controller,
                                                            const Formulation& formulation);

}  // namespace ffmpc::mpc
