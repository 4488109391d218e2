#pragma once
// Forward kinematics: data.liMi, data.oMi (q), data.ov (v), data.oa (a; no gravity).

#include <Eigen/Core>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q);
void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q,
                        const ConstVectorRef& v);
void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q,
                        const ConstVectorRef& v, const ConstVectorRef& a);

// data.oMf from data.oMi (call after forward_kinematics).
void update_frame_placements(const Model& model, Data& data);
// worldMframe of one frame from data.oMi (call after forward_kinematics); also stores data.oMf.
const SE3& update_frame_placement(const Model& model, Data& data, FrameId frame);
// data.oMf[frame] as last computed.
[[nodiscard]] inline const SE3& frame_placement(const Data& data, FrameId frame) {
  return data.oMf[frame.value];
}

}  // namespace ffmpc::multibody
