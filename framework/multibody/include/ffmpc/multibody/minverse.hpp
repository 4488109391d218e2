#pragma once
// data.Minv = M(q)⁻¹ by an ABA-like recursion that never forms M (Carpentier 2018); both
// triangles filled.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

const Eigen::MatrixXd& compute_minverse(const Model& model, Data& data, const ConstVectorRef& q);

}  // namespace ffmpc::multibody
