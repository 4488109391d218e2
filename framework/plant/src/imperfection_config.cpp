#include "ffmpc/plant/imperfection_config.hpp"

#include <fmt/format.h>
#include <array>
#include <optional>

namespace ffmpc::plant {

namespace {

// Propagates the error of a Result-returning expression.
#define FFMPC_TRY(var, expr)                                       \
  auto var##_result = (expr);                                      \
  if (!var##_result) return std::unexpected(var##_result.error()); \
  auto var = std::move(*var##_result)

// The table `name` of [plant.imperfections]: present or not, and switched on or not. A table that
// is switched off is still read, so that its values are checked and its keys are known.
struct Section {
  std::optional<ConfigView> view;
  bool enabled = true;
};

Result<Section> section(const std::optional<ConfigView>& parent, std::string_view name,
                        bool all_enabled) {
  Section s;
  s.enabled = all_enabled;
  if (!parent) return s;
  FFMPC_TRY(view, parent->optional_table(name));
  s.view = view;
  if (s.view) {
    FFMPC_TRY(enabled, s.view->get_bool("enabled", true));
    s.enabled = all_enabled && enabled;
  }
  return s;
}

Result<double> number(const Section& s, std::string_view key, double fallback,
                      const Bounds& bounds) {
  if (!s.view) return fallback;
  return s.view->get_double(key, fallback, bounds);
}

Result<int> cycles(const Section& s, std::int64_t fallback) {
  if (!s.view) return static_cast<int>(fallback);
  FFMPC_TRY(value, s.view->get_int("cycles", fallback, in(0, 100000)));
  return static_cast<int>(value);
}

// [low, high] with low <= high.
Result<std::array<double, 2>> range(const Section& s, std::string_view key,
                                    std::array<double, 2> fallback) {
  if (!s.view) return fallback;
  FFMPC_TRY(values, s.view->get_doubles(key, std::vector<double>{fallback[0], fallback[1]}));
  if (values.size() != 2 || values[0] > values[1]) {
    return std::unexpected(s.view->error(key, "must be a range [low, high] with low <= high"));
  }
  return std::array<double, 2>{values[0], values[1]};
}

}  // namespace

Result<ImperfectionSettings> read_imperfections(const ConfigView& plant, int nv) {
  ImperfectionSettings settings;
  FFMPC_TRY(low_level_rate, plant.get_double("low_level_rate_hz", 1000.0, positive()));
  settings.low_level_rate_hz = low_level_rate;

  FFMPC_TRY(imperfections, plant.optional_table("imperfections"));
  bool all = true;
  if (imperfections) {
    FFMPC_TRY(enabled, imperfections->get_bool("enabled", true));
    all = enabled;
  }

  // Sensing, eq. (30) and (32).
  FFMPC_TRY(sensing_delay, section(imperfections, "sensing_delay", all));
  FFMPC_TRY(sensing_cycles, cycles(sensing_delay, 1));
  settings.sensing.delay_cycles = sensing_delay.enabled ? sensing_cycles : 0;

  FFMPC_TRY(state_noise, section(imperfections, "state_noise", all));
  FFMPC_TRY(sigma_q, number(state_noise, "sigma_q", 1e-3, non_negative()));
  FFMPC_TRY(sigma_v, number(state_noise, "sigma_v", 1e-3, non_negative()));
  settings.sensing.state_noise.reset();
  if (state_noise.enabled) settings.sensing.state_noise = StateNoise{sigma_q, sigma_v};

  FFMPC_TRY(force_noise, section(imperfections, "force_noise", all));
  FFMPC_TRY(sigma_force, number(force_noise, "sigma", 0.01, non_negative()));
  settings.sensing.force_noise.reset();
  if (force_noise.enabled) settings.sensing.force_noise = ForceNoise{sigma_force};

  // Actuation, eq. (31).
  FFMPC_TRY(bias, section(imperfections, "torque_bias", all));
  FFMPC_TRY(scale, range(bias, "scale", {0.8, 1.2}));
  FFMPC_TRY(offset, range(bias, "offset", {2.0, 2.0}));
  settings.actuation.bias.reset();
  if (bias.enabled) settings.actuation.bias = TorqueBias{scale, offset};

  FFMPC_TRY(torque_noise, section(imperfections, "torque_noise", all));
  Eigen::VectorXd sigma_tau;
  if (torque_noise.view && torque_noise.view->has("sigma")) {
    FFMPC_TRY(values, torque_noise.view->get_doubles("sigma", non_negative()));
    if (std::ssize(values) != nv) {
      return std::unexpected(torque_noise.view->error(
          "sigma", fmt::format("needs one value per joint ({}), got {}", nv, values.size())));
    }
    sigma_tau = Eigen::Map<const Eigen::VectorXd>(values.data(), nv);
  } else if (torque_noise.enabled) {
    if (nv != 6) {
      const Error missing(ErrorKind::config,
                          fmt::format("[plant.imperfections.torque_noise] needs 'sigma' (one value "
                                      "per joint, {}): the default is for the 6-DoF iiwa",
                                      nv));
      return std::unexpected(torque_noise.view ? torque_noise.view->locate(missing, "sigma")
                                               : plant.locate(missing, "imperfections"));
    }
    sigma_tau = reference_torque_noise();
  }
  settings.actuation.noise.reset();
  if (torque_noise.enabled) settings.actuation.noise = TorqueNoise{sigma_tau};

  FFMPC_TRY(static_friction, section(imperfections, "static_friction", all));
  FFMPC_TRY(mu_s, number(static_friction, "coefficient", 1.0, non_negative()));
  FFMPC_TRY(sharpness, number(static_friction, "sharpness", 10.0, positive()));
  settings.actuation.static_friction.reset();
  if (static_friction.enabled) settings.actuation.static_friction = StaticFriction{mu_s, sharpness};

  FFMPC_TRY(viscous_friction, section(imperfections, "viscous_friction", all));
  FFMPC_TRY(mu_v, number(viscous_friction, "coefficient", 0.5, non_negative()));
  settings.actuation.viscous_friction.reset();
  if (viscous_friction.enabled) settings.actuation.viscous_friction = ViscousFriction{mu_v};

  FFMPC_TRY(actuation_delay, section(imperfections, "actuation_delay", all));
  FFMPC_TRY(actuation_cycles, cycles(actuation_delay, 1));
  settings.actuation.delay_cycles = actuation_delay.enabled ? actuation_cycles : 0;

  // OCP resolution delay, eq. (33a).
  FFMPC_TRY(ocp_delay, section(imperfections, "ocp_delay", all));
  FFMPC_TRY(delay_ms, number(ocp_delay, "delay_ms", 5.0, non_negative()));
  settings.ocp_delay.reset();
  if (ocp_delay.enabled) settings.ocp_delay = OcpDelay{delay_ms * 1e-3};

  // Low-level torque controller, eq. (33). Not an imperfection: the master switch leaves it alone.
  FFMPC_TRY(pid_view, plant.optional_table("pid"));
  PidGains gains;
  bool pid_enabled = true;
  if (pid_view) {
    FFMPC_TRY(enabled, pid_view->get_bool("enabled", true));
    FFMPC_TRY(kp, pid_view->get_double("kp", gains.kp, non_negative()));
    FFMPC_TRY(ki, pid_view->get_double("ki", gains.ki, non_negative()));
    FFMPC_TRY(kd, pid_view->get_double("kd", gains.kd, non_negative()));
    pid_enabled = enabled;
    gains = PidGains{kp, ki, kd};
  }
  settings.pid.reset();
  if (pid_enabled) settings.pid = gains;
  return settings;
}

#undef FFMPC_TRY

}  // namespace ffmpc::plant
