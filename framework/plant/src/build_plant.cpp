#include "ffmpc/plant/build_plant.hpp"

#include "ffmpc/plant/disturbance.hpp"
#include "ffmpc/plant/imperfection_config.hpp"
#include "ffmpc/plant/safety.hpp"

namespace ffmpc::plant {
namespace {

// ImperfectPlant::create names the key of a bad setting (`plant.low_level_rate_hz`, ...) but has
// no view to say where it was written: the position of its entry of [plant].
Error at_plant_key(const ConfigView& plant, Error error) {
  std::string_view key;
  if (!error.context().empty()) key = error.context().front().key_path;
  if (key.starts_with("plant.")) key.remove_prefix(6);
  const SourcePosition p = plant.position(key.substr(0, key.find('.')));
  return std::move(error).at(p.file, p.line, p.column);
}

}  // namespace

Result<PlantRun> build_plant(const ConfigView& root, const plugin::Registry& registry,
                             const multibody::RobotSetup& robot) {
  auto pv = root.table("plant");
  if (!pv) return std::unexpected(pv.error());
  auto plugin_name = pv->get_string("plugin");
  if (!plugin_name) return std::unexpected(plugin_name.error());
  auto duration = pv->get_double("duration", 10.0, positive());
  if (!duration) return std::unexpected(duration.error());
  auto seed = pv->get_int("seed", 0, non_negative());
  if (!seed) return std::unexpected(seed.error());
  const PlantSetup setup{robot.model, robot.contact_frame, &registry};
  auto plant = registry.create<Plant>(*plugin_name, *pv, setup);
  if (!plant) return std::unexpected(pv->locate(std::move(plant.error()), "plugin"));
  auto imperfections = read_imperfections(*pv, (*plant)->nv());
  if (!imperfections) return std::unexpected(imperfections.error());
  auto safety_settings = read_safety(*pv, *robot.model);
  if (!safety_settings) return std::unexpected(safety_settings.error());
  std::optional<SafetyLayer> safety;
  if (*safety_settings) {
    auto layer = SafetyLayer::create(robot.model, **safety_settings, (*plant)->rate_hz());
    if (!layer) return std::unexpected(at_plant_key(*pv, std::move(layer.error())));
    safety.emplace(std::move(*layer));
  }
  auto damping = read_safe_damping(*pv);
  if (!damping) return std::unexpected(damping.error());
  auto disturbances = read_disturbances(*pv, *robot.model);
  if (!disturbances) return std::unexpected(disturbances.error());
  auto imperfect = ImperfectPlant::create(std::move(*plant), *imperfections, std::move(safety),
                                          SafeTorque(robot.model, *damping),
                                          Disturbances(std::move(*disturbances)));
  if (!imperfect) return std::unexpected(at_plant_key(*pv, std::move(imperfect.error())));
  return PlantRun{std::make_unique<ImperfectPlant>(std::move(*imperfect)), *duration,
                  static_cast<std::uint64_t>(*seed)};
}

}  // namespace ffmpc::plant
