#include "ffmpc/plant/imperfect_plant.hpp"

#include <fmt/format.h>
#include <cmath>

namespace ffmpc::plant {

namespace {

std::unexpected<Error> bad(std::string key, std::string message) {
  return std::unexpected(Error(ErrorKind::config, std::move(message)).key(std::move(key)));
}

// A whole number of plant cycles, or an error naming the setting.
Result<int> whole_cycles(double seconds, double plant_rate_hz, std::string_view what) {
  const double cycles = seconds * plant_rate_hz;
  const double rounded = std::round(cycles);
  if (!(cycles >= 0.0) || std::abs(cycles - rounded) > 1e-6 * std::max(1.0, cycles)) {
    return fail(ErrorKind::config,
                fmt::format("{} = {} s is not a whole number of plant cycles at {} Hz", what,
                            seconds, plant_rate_hz));
  }
  return static_cast<int>(rounded);
}

}  // namespace

Result<ImperfectPlant> ImperfectPlant::create(std::unique_ptr<Plant> plant,
                                              const ImperfectionSettings& settings,
                                              std::optional<SafetyLayer> safety,
                                              std::optional<SafeTorque> safe_torque,
                                              Disturbances disturbances) {
  if (!plant) return fail(ErrorKind::invalid_argument, "ImperfectPlant needs a plant");
  const int nv = plant->nv();
  const double rate = plant->rate_hz();
  if (settings.sensing.delay_cycles < 0) {
    return bad("plant.imperfections.sensing_delay.cycles", "the sensing delay must be >= 0 cycles");
  }
  if (settings.actuation.delay_cycles < 0) {
    return bad("plant.imperfections.actuation_delay.cycles",
               "the actuation delay must be >= 0 cycles");
  }
  if (settings.actuation.noise && settings.actuation.noise->sigma.size() != nv) {
    return bad("plant.imperfections.torque_noise.sigma",
               fmt::format("torque noise has {} standard deviations for a plant with {} joints",
                           settings.actuation.noise->sigma.size(), nv));
  }
  if (!(settings.low_level_rate_hz > 0.0)) {
    return bad("plant.low_level_rate_hz", "the low-level rate must be positive");
  }
  auto divider = whole_cycles(1.0 / settings.low_level_rate_hz, rate, "the low-level period");
  if (!divider || *divider < 1) {
    return bad("plant.low_level_rate_hz",
               fmt::format("low_level_rate_hz = {} must divide the plant rate {} Hz",
                           settings.low_level_rate_hz, rate));
  }
  int ocp_cycles = 0;
  if (settings.ocp_delay) {
    auto cycles = whole_cycles(settings.ocp_delay->seconds, rate, "the OCP delay");
    if (!cycles)
      return std::unexpected(
          std::move(cycles.error()).key("plant.imperfections.ocp_delay.delay_ms"));
    ocp_cycles = *cycles;
  }
  if (safety && safety->settings().torque_limit.size() != nv) {
    return bad("plant.safety.torque_limit",
               fmt::format("the safety layer has {} torque limits for a plant with {} joints",
                           safety->settings().torque_limit.size(), nv));
  }
  if (safety && !safe_torque) {
    return fail(ErrorKind::invalid_argument, "the safety layer needs the plant's safe torque");
  }
  for (const DisturbanceSettings& d : disturbances.settings()) {
    if (auto s = plant->check_external_wrench(d.frame); !s) {
      return bad("plant.disturbance",
                 fmt::format("cannot push frame '{}': {}", d.frame_name, s.error().message()));
    }
  }
  return ImperfectPlant(std::move(plant), settings, *divider, ocp_cycles, std::move(safety),
                        std::move(safe_torque), std::move(disturbances));
}

ImperfectPlant::ImperfectPlant(std::unique_ptr<Plant> plant, const ImperfectionSettings& settings,
                               int low_level_divider, int ocp_delay_cycles,
                               std::optional<SafetyLayer> safety,
                               std::optional<SafeTorque> safe_torque, Disturbances disturbances)
    : plant_(std::move(plant)),
      settings_(settings),
      low_level_divider_(low_level_divider),
      sensing_(settings.sensing, plant_->nq(), plant_->nv()),
      actuation_(settings.actuation, plant_->nv()),
      ocp_delay_(ocp_delay_cycles, plant_->nv()),
      delayed_desired_(Eigen::VectorXd::Zero(plant_->nv())),
      motor_(Eigen::VectorXd::Zero(plant_->nv())),
      requested_(Eigen::VectorXd::Zero(plant_->nv())),
      safety_(std::move(safety)),
      safe_(std::move(safe_torque)),
      disturbances_(std::move(disturbances)) {
  if (settings.pid) {
    pid_.emplace(*settings.pid, plant_->nv(), 1.0 / settings.low_level_rate_hz);
  }
}

Status ImperfectPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& v0, std::uint64_t seed) {
  if (auto status = plant_->reset(q0, v0); !status) return status;
  rng_ = Rng(seed);
  actuation_.reset(rng_);
  if (pid_) pid_->reset();
  delayed_desired_.setZero();
  motor_.setZero();
  requested_.setZero();
  if (safety_) safety_->reset();
  disturbances_.reset(seed);
  cycle_ = 0;
  low_level_started_ = false;
  sensing_.reset(plant_->state(), rng_, measurement_);
  return {};
}

void ImperfectPlant::step(const Eigen::Ref<const Eigen::VectorXd>& desired_torque) {
  assert(desired_torque.size() == nv());
  if (!safety_) {
    low_level(desired_torque);
  } else if (const Eigen::VectorXd* admitted =
                 safety_->admit(cycle_, desired_torque, measurement_.q, measurement_.v)) {
    low_level(*admitted);
  } else {
    (*safe_)(measurement_.q, measurement_.v, measurement_.tau);
  }
  apply();
}

void ImperfectPlant::step_safe_hold() {
  assert(safe_);
  (*safe_)(measurement_.q, measurement_.v, measurement_.tau);
  // The command that follows a hold meets a low level without history, as the first one did.
  low_level_started_ = false;
  if (pid_) pid_->reset();
  apply();
}

void ImperfectPlant::safe_torque(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> tau) {
  assert(safe_);
  (*safe_)(q, v, tau);
}

void ImperfectPlant::apply() {
  requested_ = measurement_.tau;
  if (safety_) safety_->limit(cycle_, measurement_.tau);
  disturbances_.apply(plant_->state().time, *plant_);
  plant_->step(measurement_.tau);
  sensing_.sense(plant_->state(), rng_, measurement_);
  ++cycle_;
}

void ImperfectPlant::low_level(const Eigen::Ref<const Eigen::VectorXd>& desired_torque) {
  // Before the first command the delayed signal holds that command (eq. 33a for t < δ_o).
  if (!low_level_started_) ocp_delay_.fill(desired_torque);
  delayed_desired_ = ocp_delay_.push(desired_torque);
  if (cycle_ % low_level_divider_ == 0) {
    if (pid_) {
      // No torque has been measured before the first command: the controller starts without
      // error.
      if (!low_level_started_) measurement_.tau = delayed_desired_;
      pid_->step(delayed_desired_, measurement_.tau, motor_,
                 safety_ ? &safety_->saturation() : nullptr);
    } else {
      motor_ = delayed_desired_;
    }
  }
  low_level_started_ = true;
  // Friction acts on the latest measured velocity v̂, as eq. (31) writes it.
  actuation_.apply(motor_, measurement_.v, rng_, measurement_.tau);
}

}  // namespace ffmpc::plant
