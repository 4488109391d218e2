#pragma once
// The linear visco-elastic contact model (eq. 16-18): λ = -KΔp - Bṗ, hence λ̇ = -Kṗ - Bp̈ (the
// anchor is fixed, ṗ_c = 0), with K, B diagonal, one value per force axis. It does not depend on
// λ or Δp. Registered as contact_model "linear" by the force_feedback plugin.
// Config keys of [controller.contact]: stiffness = [K] or [Kx, Ky, Kz] (N/m, >= 0; one value is
// used for every axis), damping = [B] or [Bx, By, Bz] (N·s/m, >= 0). The study: K = 1000, B = 100.
#include <memory>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/contact_model.hpp"

namespace ffmpc::formulations {

[[nodiscard]] Result<std::unique_ptr<mpc::ContactModel>> make_linear_contact_model(
    const mpc::ContactModelContext& context, const ConfigView& contact);

}  // namespace ffmpc::formulations
