#pragma once
// Composite rigid-body algorithm: data.M = M(q), both triangles filled.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

const Eigen::MatrixXd& crba(const Model& model, Data& data, const ConstVectorRef& q);

}  // namespace ffmpc::multibody
