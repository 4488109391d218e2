#include "ffmpc/plant/safety.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffmpc/core/log.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/multibody/robot_setup.hpp"

namespace ffmpc::plant {

SafeTorque::SafeTorque(std::shared_ptr<const multibody::Model> model, double damping)
    : model_(std::move(model)),
      data_(std::make_unique<multibody::Data>(*model_)),
      damping_(damping) {}

void SafeTorque::operator()(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& v,
                            Eigen::Ref<Eigen::VectorXd> tau) {
  tau = multibody::compute_generalized_gravity(*model_, *data_, q) - damping_ * v;
}

namespace {

struct SafetyKeys {
  bool enabled = true;
  multibody::TorqueLimitKeys limit;
  std::optional<double> torque_rate_limit;
  double reject_factor = SafetySettings{}.reject_factor;
  double position_margin = SafetySettings{}.position_margin;
  double damping = SafetySettings{}.damping;
  static void declare(Declaration<SafetyKeys>& d) {
    d.key("enabled", &SafetyKeys::enabled).doc("the safety layer on; damping counts either way");
    d.embed(&SafetyKeys::limit);
    d.key("torque_rate_limit", &SafetyKeys::torque_rate_limit)
        .bounds(positive())
        .unit("N m/s")
        .doc("the largest change of the applied torque; absent: none");
    d.key("reject_factor", &SafetyKeys::reject_factor)
        .bounds(at_least(1.0))
        .doc("a desired torque beyond this many torque limits is refused");
    d.key("position_margin", &SafetyKeys::position_margin)
        .bounds(non_negative())
        .unit("rad")
        .doc("beyond the URDF's position limits by this, the safe torque takes over");
    d.key("damping", &SafetyKeys::damping)
        .bounds(non_negative())
        .unit("N m s/rad")
        .doc("d of the safe torque g(q) - d v (safe mode, watchdog, safe hold)");
  }
};

}  // namespace

KeyList safety_keys() {
  return keys<SafetyKeys>();
}

Result<double> read_safe_damping(const ConfigView& plant) {
  const std::optional<ConfigView> table = FFMPC_TRY(plant.optional_table("safety"));
  if (!table) return SafetySettings{}.damping;
  return FFMPC_TRY(parse<SafetyKeys>(*table)).damping;
}

Result<std::optional<SafetySettings>> read_safety(const ConfigView& plant,
                                                  const multibody::Model& model) {
  const std::optional<ConfigView> table = FFMPC_TRY(plant.optional_table("safety"));
  SafetySettings s;
  s.torque_limit = model.effort_limit;
  if (!table) return s;
  const SafetyKeys keys = FFMPC_TRY(parse<SafetyKeys>(*table));
  s.torque_limit = FFMPC_TRY(multibody::read_torque_limit(*table, model));
  s.torque_rate_limit = keys.torque_rate_limit;
  s.reject_factor = keys.reject_factor;
  s.position_margin = keys.position_margin;
  s.damping = keys.damping;
  if (!keys.enabled) return std::nullopt;
  return s;
}

Result<SafetyLayer> SafetyLayer::create(std::shared_ptr<const multibody::Model> model,
                                        const SafetySettings& settings, double rate_hz) {
  if (!model) return fail(ErrorKind::invalid_argument, "the safety layer needs the robot model");
  const auto nv = model->nv;
  if (settings.torque_limit.size() != nv) {
    return std::unexpected(
        Error(ErrorKind::config, fmt::format("the torque limit needs {} values", nv))
            .key("plant.safety.torque_limit"));
  }
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (!(settings.torque_limit[i] > 0.0) || !std::isfinite(settings.torque_limit[i])) {
      return std::unexpected(
          Error(ErrorKind::config,
                fmt::format("joint {} has no positive torque limit (the URDF's effort limit is "
                            "{}): set plant.safety.torque_limit",
                            model->joints[static_cast<std::size_t>(i) + 1].name,
                            settings.torque_limit[i]))
              .key("plant.safety.torque_limit"));
    }
  }
  if (!(rate_hz > 0.0)) return fail(ErrorKind::invalid_argument, "the plant rate must be > 0");
  return SafetyLayer(std::move(model), settings, rate_hz);
}

SafetyLayer::SafetyLayer(std::shared_ptr<const multibody::Model> model,
                         const SafetySettings& settings, double rate_hz)
    : model_(std::move(model)),
      settings_(settings),
      rate_(rate_hz),
      accepted_(Eigen::VectorXd::Zero(model_->nv)),
      previous_(Eigen::VectorXd::Zero(model_->nv)),
      saturation_(Eigen::VectorXd::Zero(model_->nv)) {
  last_event_.fill(-2);
}

void SafetyLayer::reset() {
  counts_ = {};
  has_previous_ = false;
  saturation_.setZero();
  last_event_.fill(-2);
}

std::string SafetyLayer::joint(Eigen::Index i) const {
  return model_->joints[static_cast<std::size_t>(i) + 1].name;
}

void SafetyLayer::note(Kind kind, std::int64_t cycle, const std::string& what) {
  if (last_event_[kind] != cycle - 1) {
    log_warning(
        "safety at t = {:.4f} s (cycle {}): {}; further such cycles in a row are "
        "counted, not logged",
        time(cycle), cycle, what);
  }
  last_event_[kind] = cycle;
}

const Eigen::VectorXd* SafetyLayer::admit(std::int64_t cycle,
                                          const Eigen::Ref<const Eigen::VectorXd>& desired,
                                          const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const Eigen::Ref<const Eigen::VectorXd>& v) {
  const Eigen::Index n = desired.size();
  // A limit left: position beyond the margin, or velocity beyond the URDF's.
  Eigen::Index out_q = -1, out_v = -1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double m = settings_.position_margin;
    if (out_q < 0 && (!(q[i] >= model_->lower_position_limit[i] - m) ||
                      !(q[i] <= model_->upper_position_limit[i] + m))) {
      out_q = i;
    }
    // A URDF velocity limit of 0 means none was given.
    const double v_max = model_->velocity_limit[i];
    if (out_v < 0 && v_max > 0.0 && !(std::abs(v[i]) <= v_max)) out_v = i;
  }
  counts_.position_limit_cycles += out_q >= 0 ? 1 : 0;
  counts_.velocity_limit_cycles += out_v >= 0 ? 1 : 0;
  if (out_q >= 0) {
    note(kPosition, cycle,
         fmt::format("joint {} at q = {:.4f} rad, outside [{:.4f}, {:.4f}] by more than {} rad",
                     joint(out_q), q[out_q], model_->lower_position_limit[out_q],
                     model_->upper_position_limit[out_q], settings_.position_margin));
  }
  if (out_v >= 0) {
    note(kVelocity, cycle,
         fmt::format("joint {} at v = {:.4f} rad/s, beyond its limit {:.4f} rad/s", joint(out_v),
                     v[out_v], model_->velocity_limit[out_v]));
  }
  if ((out_q >= 0 || out_v >= 0) && !safe_mode()) {
    counts_.first_safe_cycle = cycle;
    log_warning(
        "safety at t = {:.4f} s (cycle {}): a joint limit was left: safe mode (the safe "
        "torque g(q) - {} v) until the end of the run",
        time(cycle), cycle, settings_.damping);
  }

  // The command: every joint within reject_factor × its limit, and finite.
  Eigen::Index wild = -1;
  for (Eigen::Index i = 0; i < n && wild < 0; ++i) {
    if (!(std::abs(desired[i]) <= settings_.reject_factor * settings_.torque_limit[i])) wild = i;
  }
  if (wild >= 0) {
    ++counts_.rejected_commands;
    note(kRejected, cycle,
         fmt::format("command rejected: joint {} asks {:.4g} N·m, beyond {} × its limit {:.4g} "
                     "N·m; {}",
                     joint(wild), desired[wild], settings_.reject_factor,
                     settings_.torque_limit[wild],
                     counts_.command_accepted ? "the previous command is kept"
                                              : "the safe torque is applied (no command yet)"));
  } else {
    accepted_ = desired;
    counts_.command_accepted = true;
  }
  if (safe_mode() || !counts_.command_accepted) {
    ++counts_.safe_cycles;
    if (safe_mode() && counts_.command_accepted) ++counts_.safe_cycles_after_command;
    return nullptr;
  }
  return &accepted_;
}

void SafetyLayer::limit(std::int64_t cycle, Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Index n = tau.size();
  Eigen::Index clamped = -1, rated = -1;
  double asked = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double limit = settings_.torque_limit[i];
    double t = tau[i];
    double s = 0.0;
    // A non-finite torque never reaches the robot: NaN goes to 0 (then the rate limit).
    if (std::isnan(t)) t = 0.0;
    if (t > limit || t < -limit) {
      s = t > 0 ? 1.0 : -1.0;
      if (clamped < 0) {
        clamped = i;
        asked = tau[i];
      }
      t = std::clamp(t, -limit, limit);
    }
    if (settings_.torque_rate_limit && has_previous_) {
      const double step = *settings_.torque_rate_limit / rate_;
      const double low = previous_[i] - step, high = previous_[i] + step;
      if (t > high || t < low) {
        s = t > high ? 1.0 : -1.0;
        if (rated < 0) rated = i;
        t = std::clamp(t, low, high);
      }
    }
    tau[i] = t;
    saturation_[i] = s;
  }
  previous_ = tau;
  has_previous_ = true;
  counts_.clamped_cycles += clamped >= 0 ? 1 : 0;
  counts_.rate_limited_cycles += rated >= 0 ? 1 : 0;
  if (clamped >= 0) {
    note(kClamped, cycle,
         fmt::format("joint {} torque {:.4g} N·m clamped to its limit {:.4g} N·m", joint(clamped),
                     asked, settings_.torque_limit[clamped]));
  }
  if (rated >= 0) {
    note(kRateLimited, cycle,
         fmt::format("joint {} torque rate limited to {} N·m/s", joint(rated),
                     *settings_.torque_rate_limit));
  }
}

}  // namespace ffmpc::plant
