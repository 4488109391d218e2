// The sim_bullet plugin: registers the Bullet plant as plant "sim_bullet".
#include "bullet_plant.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace {

ffmpc::Result<std::unique_ptr<ffmpc::plant::Plant>> make_bullet_plant(
    const ffmpc::ConfigView& plant, const ffmpc::plant::PlantSetup& setup) {
  const auto settings = FFMPC_TRY(ffmpc::sim_bullet::read_settings(plant));
  auto made = ffmpc::sim_bullet::BulletPlant::create(setup, settings);
  if (!made) return std::unexpected(plant.locate(std::move(made.error()), "plugin"));
  return std::unique_ptr<ffmpc::plant::Plant>(std::move(*made));
}

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::plant::Plant>("sim_bullet", make_bullet_plant,
                                    ffmpc::sim_bullet::settings_keys());
}

}  // namespace

FFMPC_PLUGIN("0.1.0", register_factories)
