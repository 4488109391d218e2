#pragma once
// Frame velocity and acceleration from the last forward_kinematics (with v, resp. v and a).
// The spatial quantities are [linear; angular] in the requested ReferenceFrame. The classical
// linear acceleration of the frame origin is the spatial linear part plus ω × v (eq. 18-20;
// docs/architecture.md "Errata of the paper"). All use data.oMi / data.ov / data.oa; they do not
// need update_frame_placements.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

[[nodiscard]] Motion frame_velocity(const Model& model, const Data& data, FrameId frame,
                                    ReferenceFrame rf);
[[nodiscard]] Motion frame_acceleration(const Model& model, const Data& data, FrameId frame,
                                        ReferenceFrame rf);
// Classical (not spatial) linear acceleration of the frame origin, in local or world-aligned
// axes (world is the same as local_world_aligned for a point's acceleration).
[[nodiscard]] Vector3 frame_classical_acceleration(const Model& model, const Data& data,
                                                   FrameId frame, ReferenceFrame rf);

}  // namespace ffmpc::multibody
