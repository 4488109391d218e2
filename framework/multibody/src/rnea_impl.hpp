#pragma once
// Internal entry points shared between algorithm files.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody::detail {

void rnea_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef* v,
               const ConstVectorRef* a, const ExternalForce* force, Eigen::VectorXd& tau);
void rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                      const ConstVectorRef* v, const ConstVectorRef* a, const ExternalForce* force);
void aba_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef& v,
              const ConstVectorRef& tau, const ExternalForce* force);

}  // namespace ffmpc::multibody::detail
