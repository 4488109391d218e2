#pragma once
// The nodes' simple constraints of a formulation from [controller.constraints], all off by
// default: joint torque limits on every signal that is a joint torque (tau of classical and
// force_feedback, the state and w of torque_feedback), a minimum normal force and a friction cone
// on force_feedback's force state. Their keys are declared in constraints.cpp (constraint_keys)
// and listed in docs/config.md. The solver (controller.solver = "csqp") enforces them on every
// node (state bounds on x_1..x_N). A constraint the formulation cannot express (normal_force
// without a force state) is an error at its key.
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
