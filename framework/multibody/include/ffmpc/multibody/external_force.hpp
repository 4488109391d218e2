#pragma once
// A wrench applied by the environment on the robot at a frame, e.g. the contact force λ.

#include "ffmpc/multibody/model.hpp"
#include "ffmpc/multibody/spatial.hpp"

namespace ffmpc::multibody {

struct ExternalForce {
  FrameId frame;
  // local: the wrench's components are in the frame's axes (it rotates with the body);
  // local_world_aligned: world axes at the frame origin (it is held fixed in the world as q
  // changes, docs/architecture.md "Errata of the paper", eq. 18-20). world is not accepted.
  ReferenceFrame reference = ReferenceFrame::local_world_aligned;
  Force wrench = Force::Zero();  // [force; torque about the frame origin]
};

}  // namespace ffmpc::multibody
