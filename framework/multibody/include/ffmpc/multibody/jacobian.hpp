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
// forward_kinematics(q, v) + data.J + data.dJ = d/dt data.J (= ov_i × J_i, world frame).
void compute_joint_jacobians_time_variation(const Model& model, Data& data, const ConstVectorRef& q,
                                            const ConstVectorRef& v);

// J (6 x nv, zero outside the frame's support) from data.oMi and data.J.
void frame_jacobian(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf,
                    MatrixRef J);
// dJ/dt (6 x nv) of frame_jacobian in rf, from data.oMi, data.ov, data.J, data.dJ (after
// compute_joint_jacobians_time_variation). J a + dJ v = d/dt (J v): the spatial acceleration in
// LOCAL and WORLD; in LOCAL_WORLD_ALIGNED its linear part is the classical acceleration of the
// frame origin, so (dJ v).head(3) there is the classical drift γ of eq. (4).
void frame_jacobian_time_variation(const Model& model, const Data& data, FrameId frame,
                                   ReferenceFrame rf, MatrixRef dJ);

}  // namespace ffmpc::multibody
