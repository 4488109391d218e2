#pragma once
// Reading the imperfections and the low-level torque controller from a config's [plant] table:
// low_level_rate_hz, [plant.imperfections] with one table per imperfection, [plant.pid]
// (imperfection_keys(); docs/config.md).
//
// Every table is optional and every `enabled` defaults to true: a config without them gets the
// study's imperfections with the paper's delays. The reference code differs in three places; to
// reproduce it set actuation_delay.cycles = 0 (its 1-cycle buffer returned the newest sample) and
// ocp_delay.enabled = false (its delayed command was discarded). The paper draws the offset from
// [-2, 2]; the reference (and the default) uses offset = [2.0, 2.0].

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"

namespace ffmpc::plant {

// `plant` is the [plant] table; `nv` sizes the per-joint vectors (torque_noise.sigma must have nv
// entries; its default is the study's, for nv = 6).
[[nodiscard]] Result<ImperfectionSettings> read_imperfections(const ConfigView& plant, int nv);
[[nodiscard]] KeyList imperfection_keys();

}  // namespace ffmpc::plant
