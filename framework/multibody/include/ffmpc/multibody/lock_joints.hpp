#pragma once
// Reduced models: joints locked at given values become fixed; their body is merged into the
// parent body and their frames are kept (re-attached). The polishing study locks A7 at 0.

#include "ffmpc/core/error.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/multibody/urdf.hpp"

namespace ffmpc::multibody {

// Fails with the closest joint names when a name is not a moving joint of `model`.
[[nodiscard]] Result<Model> lock_joints(const Model& model, const LockedJoints& locked);

}  // namespace ffmpc::multibody
