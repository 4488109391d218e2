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

// [plant]'s own keys (the plant plugin reads its own there too).
struct PlantKeys {
  std::string plugin;
  double duration = 10.0;
  std::int64_t seed = 0;
  static void declare(Declaration<PlantKeys>& d) {
    d.key("plugin", &PlantKeys::plugin).required().doc("the plant: a registry entry of kind plant");
    d.key("duration", &PlantKeys::duration).bounds(positive()).unit("s").doc("the run's length");
    d.key("seed", &PlantKeys::seed)
        .bounds(non_negative())
        .doc("the seed of every random draw of the run (noise, bias, pushes)");
  }
};

}  // namespace

KeyList plant_keys() {
  KeyList out = keys<PlantKeys>();
  for (KeyInfo& k : imperfection_keys()) out.push_back(std::move(k));
  return out;
}

Result<PlantRun> build_plant(const ConfigView& root, const plugin::Registry& registry,
                             const multibody::RobotSetup& robot) {
  auto pv = root.table("plant");
  if (!pv) return std::unexpected(pv.error());
  const PlantKeys keys = FFMPC_TRY(parse<PlantKeys>(*pv));
  const PlantSetup setup{robot.model, robot.contact_frame, &registry};
  auto plant = registry.create<Plant>(keys.plugin, *pv, setup);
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
  return PlantRun{std::make_unique<ImperfectPlant>(std::move(*imperfect)), keys.duration,
                  static_cast<std::uint64_t>(keys.seed)};
}

}  // namespace ffmpc::plant
