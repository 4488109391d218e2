#pragma once
// Analytic derivatives of a frame's spatial velocity and acceleration (in rf) w.r.t. q, v, a,
// and of the classical linear acceleration of its origin (what eq. 23 needs: p̈ = J q̈ + J̇ q̇ in
// LOCAL_WORLD_ALIGNED). Call forward_kinematics(q, v, a) and compute_joint_jacobians (or
// compute_kinematics_derivatives, which does both) first. Outputs are 6 x nv (3 x nv for the
// classical acceleration). Note ∂v/∂v = ∂a/∂a = J (frame_jacobian in rf).

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

// forward_kinematics(q, v, a) + data.J.
void compute_kinematics_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                    const ConstVectorRef& v, const ConstVectorRef& a);

void frame_velocity_derivatives(const Model& model, const Data& data, FrameId frame,
                                ReferenceFrame rf, MatrixRef dv_dq, MatrixRef dv_dv);
void frame_acceleration_derivatives(const Model& model, const Data& data, FrameId frame,
                                    ReferenceFrame rf, MatrixRef dv_dq, MatrixRef dv_dv,
                                    MatrixRef da_dq, MatrixRef da_dv, MatrixRef da_da);
// Classical linear acceleration of the frame origin (rf: local or local_world_aligned).
void frame_classical_acceleration_derivatives(const Model& model, const Data& data, FrameId frame,
                                              ReferenceFrame rf, MatrixRef dacc_dq,
                                              MatrixRef dacc_dv, MatrixRef dacc_da);
// What a contact point needs, in one sweep: the linear velocity ṗ and the classical acceleration
// p̈ of the frame origin in LOCAL_WORLD_ALIGNED; dvel_dq = ∂ṗ/∂q, dacc_dq = ∂p̈/∂q, dacc_dv =
// ∂p̈/∂v (3 x nv each; ∂ṗ/∂v = ∂p̈/∂a = the linear rows of the frame Jacobian). The same columns
// as frame_velocity_derivatives and frame_classical_acceleration_derivatives.
void frame_point_derivatives(const Model& model, const Data& data, FrameId frame, MatrixRef dvel_dq,
                             MatrixRef dacc_dq, MatrixRef dacc_dv);

}  // namespace ffmpc::multibody
