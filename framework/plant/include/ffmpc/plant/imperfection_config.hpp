#pragma once
// Reading the imperfections and the low-level torque controller from a config's [plant] table:
//
//   [plant]                              low_level_rate_hz = 1000
//   [plant.imperfections]                enabled = true        (false: an ideal robot)
//   [plant.imperfections.sensing_delay]  enabled, cycles = 1                       (eq. 30, 32)
//   [plant.imperfections.state_noise]    enabled, sigma_q = 1e-3, sigma_v = 1e-3   (eq. 30)
//   [plant.imperfections.force_noise]    enabled, sigma = 0.01                     (eq. 32)
//   [plant.imperfections.torque_bias]    enabled, scale = [0.8, 1.2], offset = [2.0, 2.0]
//   [plant.imperfections.torque_noise]   enabled, sigma = [0.03, 0.03, 0.02, 0.02, 0.01, 0.01]
//   [plant.imperfections.static_friction]  enabled, coefficient = 1.0, sharpness = 10.0
//   [plant.imperfections.viscous_friction] enabled, coefficient = 0.5           (eq. 31)
//   [plant.imperfections.actuation_delay]  enabled, cycles = 1
//   [plant.imperfections.ocp_delay]      enabled, delay_ms = 5.0                   (eq. 33a)
//   [plant.pid]                          enabled = true, kp = 0.7, ki = 0.01, kd = 1e-5
//
// Every table is optional and every `enabled` defaults to true: a config without them gets the
// study's imperfections with the paper's delays. The reference code differs in three places; to
// reproduce it set actuation_delay.cycles = 0 (its 1-cycle buffer returned the newest sample) and
// ocp_delay.enabled = false (its delayed command was discarded). The paper draws the offset from
// [-2, 2]; the reference (and the default) uses offset = [2.0, 2.0].

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"

namespace ffmpc::plant {

// `plant` is the [plant] table; `nv` sizes the per-joint vectors (torque_noise.sigma must have nv
// entries; its default is the study's, for nv = 6).
[[nodiscard]] Result<ImperfectionSettings> read_imperfections(const ConfigView& plant, int nv);

}  // namespace ffmpc::plant
