// A plant plugin built out of tree, `[plant] plugin = "sensor_fault"`: another plant (sim_bullet
// by default), made by name through the registry, whose force sensor fails for a while. From
// `start` for `duration` seconds the sensor reads r + b n, with b the `bias` (N, default 0), n
// the measured axis and r
//   kind = "bias":    the true force,
//   kind = "stuck":   the force it read when the fault began,
//   kind = "dropout": zero,
// and the true force again afterwards. The plant's true state is untouched: the log's
// lambda_true_z and the metrics keep the true force, lambda_meas_z (and the controller) see the
// fault, after the sensing delay and noise of [plant.imperfections]. The keys of
// [plant.sensor_fault] are declared in Fault below (`ffmpc config-reference` lists them);
// docs/tutorials/plant.md walks through it.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/plant/plant.hpp"
#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace sensor_fault {

using namespace ffmpc;

enum class Kind { bias, stuck, dropout };

// The keys of [plant.sensor_fault].
struct Fault {
  std::string wraps = "sim_bullet", kind = "bias";
  double start = 0.0, duration = 0.0, bias = 0.0;
  static void declare(Declaration<Fault>& d) {
    d.key("wraps", &Fault::wraps).doc("the plant wrapped, which reads the rest of [plant]");
    d.key("kind", &Fault::kind)
        .choices({"bias", "stuck", "dropout"})
        .doc("the reading: the true force, the one of the fault's first cycle, or zero; + bias");
    d.key("start", &Fault::start).required().bounds(non_negative()).unit("s");
    d.key("duration", &Fault::duration).required().bounds(positive()).unit("s");
    d.key("bias", &Fault::bias).unit("N").doc("added along the measured axis during the fault");
    d.check([](const ConfigView& view, Fault& f) -> Status {
      if (f.wraps == "sensor_fault")
        return std::unexpected(view.error("wraps", "cannot be itself"));
      return {};
    });
  }
};
struct Keys {
  Fault sensor_fault;
  static void declare(Declaration<Keys>& d) {
    d.key("sensor_fault", &Keys::sensor_fault).doc("the force sensor's fault");
  }
};

class SensorFault final : public plant::Plant {
 public:
  SensorFault(std::unique_ptr<plant::Plant> plant, const Fault& fault)
      : plant_(std::move(plant)),
        fault_(fault),
        kind_(fault.kind == "stuck"     ? Kind::stuck
              : fault.kind == "dropout" ? Kind::dropout
                                        : Kind::bias) {}

  [[nodiscard]] int nq() const override { return plant_->nq(); }
  [[nodiscard]] int nv() const override { return plant_->nv(); }
  [[nodiscard]] double rate_hz() const override { return plant_->rate_hz(); }
  [[nodiscard]] Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& v0) override {
    auto s = plant_->reset(q0, v0);
    sense();
    return s;
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau) override {
    plant_->step(tau);
    sense();
  }
  [[nodiscard]] const plant::PlantState& state() const override { return state_; }
  [[nodiscard]] Status check_external_wrench(multibody::FrameId frame) const override {
    return plant_->check_external_wrench(frame);
  }
  void apply_external_wrench(multibody::FrameId frame, const Eigen::Vector3d& force,
                             const Eigen::Vector3d& torque) override {
    plant_->apply_external_wrench(frame, force, torque);
  }

 private:
  // The wrapped plant's state, with what the failing sensor reads (same sizes each step: the copy
  // allocates nothing).
  void sense() {
    const plant::PlantState& truth = plant_->state();
    state_ = truth;
    if (truth.time < fault_.start || truth.time >= fault_.start + fault_.duration) {
      held_.reset();
      return;
    }
    const Eigen::Vector3d bias = fault_.bias * truth.force_axis;
    const Eigen::Vector3d read = truth.sensed_force.value_or(truth.contact_force);
    switch (kind_) {
      case Kind::bias: state_.sensed_force = read + bias; break;
      case Kind::stuck:  // the reading of the fault's first cycle, held
        if (!held_) held_ = read + bias;
        state_.sensed_force = held_;
        break;
      case Kind::dropout: state_.sensed_force = bias; break;
    }
  }

  std::unique_ptr<plant::Plant> plant_;
  Fault fault_;
  Kind kind_;
  plant::PlantState state_;
  std::optional<Eigen::Vector3d> held_;  // "stuck": the reading held since the fault began
};

Result<std::unique_ptr<plant::Plant>> make(const ConfigView& plant,
                                           const plant::PlantSetup& setup) {
  const Keys k = FFMPC_TRY(parse<Keys>(plant));
  const ConfigView view = FFMPC_TRY(plant.table("sensor_fault"));
  if (setup.registry == nullptr) {
    return std::unexpected(view.error("wraps", "cannot be made: the plant setup has no registry"));
  }
  auto wrapped = setup.registry->create<plant::Plant>(k.sensor_fault.wraps, plant, setup);
  if (!wrapped) return std::unexpected(view.locate(std::move(wrapped.error()), "wraps"));
  return std::make_unique<SensorFault>(std::move(*wrapped), k.sensor_fault);
}

void register_factories(plugin::Registry& registry) {
  registry.add<plant::Plant>("sensor_fault", make, keys<Keys>());
}

}  // namespace sensor_fault

FFMPC_PLUGIN("1.0.0", sensor_fault::register_factories)
