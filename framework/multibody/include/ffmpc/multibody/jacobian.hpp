#pragma once
// Joint and frame Jacobians. Rows [linear; angular]; J maps v to the frame's spatial velocity
// in the requested ReferenceFrame (so frame_velocity = J v).

#include <Eigen/Core>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

// forward_kinematics(q) + data.J (world joint Jacobians).
void compute_joint_jacobians(const Model& model, Data& data, const ConstVectorRef& q);
// data.dJ = d/dt data.J from the data of forward_kinematics(q, v) and data.J
// (call compute_joint_jacobians, then forward_kinematics(q, v) or use the one with v).
void compute_joint_jacobians_time_variation(const Model& model, Data& data, const ConstVectorRef& q,
                                            const ConstVectorRef& v);

// J (6 x nv, zero outside the frame's support) from data.oMi and data.J.
void frame_jacobian(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf,
                    MatrixRef J);
// dJ/dt (6 x nv) from data.oMi, data.ov, data.J, data.dJ
// (after compute_joint_jacobians_time_variation). The drift is dJ v; for local_world_aligned
// the classical drift of the origin is (dJ v).head(3) + ω × (J v).head(3).
void frame_jacobian_time_variation(const Model& model, const Data& data, FrameId frame,
                                   ReferenceFrame rf, MatrixRef dJ);

}  // namespace ffmpc::multibody
