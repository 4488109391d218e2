#pragma once
// Assembles the plant of a config (docs/architecture.md, "Assembly"): the plugin of [plant] on
// the robot, behind the imperfections and the torque PID of [plant.imperfections] and
// [plant.pid], the safety layer of [plant.safety], the pushes of [[plant.disturbance]], and the
// run's extent. It builds nothing of the controller: a plant process needs
// no formulation.
//   [plant]  plugin (a registered plant), duration = 10.0 (s), seed = 0, and the plugin's keys
#include <cstdint>
#include <memory>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::plant {

// The plant and the run it makes.
struct PlantRun {
  std::unique_ptr<ImperfectPlant> plant;
  double duration = 10.0;  // s of simulated (or driven) time
  std::uint64_t seed = 0;  // of the imperfections' draws
};

// The declaration of [plant]'s own keys (with imperfection_keys()).
[[nodiscard]] KeyList plant_keys();

// `root` is the whole config; `robot` its [robot] (multibody::read_robot).
[[nodiscard]] Result<PlantRun> build_plant(const ConfigView& root, const plugin::Registry& registry,
                                           const multibody::RobotSetup& robot);

}  // namespace ffmpc::plant
