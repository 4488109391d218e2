#pragma once
// The linear visco-elastic contact model (eq. 16-18): λ = -KΔp - Bṗ, hence λ̇ = -Kṗ - Bp̈ (the
// anchor is fixed, ṗ_c = 0), with K, B diagonal, one value per force axis. It does not depend on
// λ or Δp. Registered as contact_model "linear" by the force_feedback plugin.
// Its keys of [controller.contact]: docs/config.md. The study: K = 1000, B = 100.
#include <memory>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/contact_model.hpp"

namespace ffmpc::formulations {

[[nodiscard]] Result<std::unique_ptr<mpc::ContactModel>> make_linear_contact_model(
    const mpc::ContactModelContext& context, const ConfigView& contact);
[[nodiscard]] KeyList linear_contact_model_keys();

}  // namespace ffmpc::formulations
