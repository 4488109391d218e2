#pragma once
// Internal entry points shared between algorithm files.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody::detail {

void rnea_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef* v,
               const ConstVectorRef* a, const ExternalForce* force, Eigen::VectorXd& tau);
// kinematics_done: data.oMi, data.J and data.ov already hold the state's (as after aba_into).
void rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                      const ConstVectorRef* v, const ConstVectorRef* a, const ExternalForce* force,
                      bool kinematics_done);
void aba_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef& v,
              const ConstVectorRef& tau, const ExternalForce* force);

}  // namespace ffmpc::multibody::detail
