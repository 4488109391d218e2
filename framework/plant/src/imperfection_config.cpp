#include "ffmpc/plant/imperfection_config.hpp"

#include <fmt/format.h>
#include <optional>

namespace ffmpc::plant {

namespace {

// A table of [plant.imperfections]: switched on by its own `enabled` and the master switch. A
// table that is switched off is still read, so that its values are checked and its keys known.
template <class K>
struct Switchable {
  bool enabled = true;
  K keys;
  static void declare(Declaration<Switchable>& d) {
    d.key("enabled", &Switchable::enabled).doc("this imperfection on (if the master switch is)");
    d.embed(&Switchable::keys);
  }
};

struct Cycles {
  int cycles = 1;
  static void declare(Declaration<Cycles>& d) {
    d.key("cycles", &Cycles::cycles).bounds(in(0, 100000)).doc("the delay in plant cycles");
  }
};

struct StateNoiseKeys {
  double sigma_q = StateNoise{}.sigma_q, sigma_v = StateNoise{}.sigma_v;
  static void declare(Declaration<StateNoiseKeys>& d) {
    d.key("sigma_q", &StateNoiseKeys::sigma_q).bounds(non_negative()).unit("rad").doc("σ of q̂");
    d.key("sigma_v", &StateNoiseKeys::sigma_v).bounds(non_negative()).unit("rad/s").doc("σ of v̂");
  }
};

struct ForceNoiseKeys {
  double sigma = ForceNoise{}.sigma;
  static void declare(Declaration<ForceNoiseKeys>& d) {
    d.key("sigma", &ForceNoiseKeys::sigma)
        .bounds(non_negative())
        .unit("N")
        .doc("σ of each world component of λ̂");
  }
};

Status check_range(const ConfigView& view, std::string_view key, const std::vector<double>& v) {
  if (v.size() == 2 && v[0] <= v[1]) return {};
  return std::unexpected(view.error(key, "must be a range [low, high] with low <= high"));
}

struct TorqueBiasKeys {
  std::vector<double> scale{0.8, 1.2}, offset{2.0, 2.0};
  static void declare(Declaration<TorqueBiasKeys>& d) {
    d.key("scale", &TorqueBiasKeys::scale).doc("[low, high] of the factor a, per joint");
    d.key("offset", &TorqueBiasKeys::offset).unit("N m").doc("[low, high] of the offset b");
    d.check([](const ConfigView& view, TorqueBiasKeys& k) -> Status {
      FFMPC_TRY(check_range(view, "scale", k.scale));
      return check_range(view, "offset", k.offset);
    });
  }
};

struct TorqueNoiseKeys {
  std::optional<Eigen::VectorXd> sigma;
  static void declare(Declaration<TorqueNoiseKeys>& d) {
    d.key("sigma", &TorqueNoiseKeys::sigma)
        .bounds(non_negative())
        .unit("N m")
        .doc("σ_τ per joint; default: the study's, for the 6-DoF iiwa");
  }
};

struct StaticFrictionKeys {
  double coefficient = StaticFriction{}.coefficient, sharpness = StaticFriction{}.sharpness;
  static void declare(Declaration<StaticFrictionKeys>& d) {
    d.key("coefficient", &StaticFrictionKeys::coefficient)
        .bounds(non_negative())
        .unit("N m")
        .doc("μ_s");
    d.key("sharpness", &StaticFrictionKeys::sharpness)
        .bounds(positive())
        .unit("s/rad")
        .doc("k of tanh(k v̂)");
  }
};

struct ViscousFrictionKeys {
  double coefficient = ViscousFriction{}.coefficient;
  static void declare(Declaration<ViscousFrictionKeys>& d) {
    d.key("coefficient", &ViscousFrictionKeys::coefficient)
        .bounds(non_negative())
        .unit("N m s/rad")
        .doc("μ_v");
  }
};

struct OcpDelayKeys {
  double delay_ms = 5.0;
  static void declare(Declaration<OcpDelayKeys>& d) {
    d.key("delay_ms", &OcpDelayKeys::delay_ms)
        .bounds(non_negative())
        .unit("ms")
        .doc("δ_o, the solve's delay (whole plant cycles)");
  }
};

struct ImperfectionsKeys {
  bool enabled = true;
  Switchable<Cycles> sensing_delay, actuation_delay;
  Switchable<StateNoiseKeys> state_noise;
  Switchable<ForceNoiseKeys> force_noise;
  Switchable<TorqueBiasKeys> torque_bias;
  Switchable<TorqueNoiseKeys> torque_noise;
  Switchable<StaticFrictionKeys> static_friction;
  Switchable<ViscousFrictionKeys> viscous_friction;
  Switchable<OcpDelayKeys> ocp_delay;
  static void declare(Declaration<ImperfectionsKeys>& d) {
    d.key("enabled", &ImperfectionsKeys::enabled).doc("the master switch (false: an ideal robot)");
    d.key("sensing_delay", &ImperfectionsKeys::sensing_delay).doc("eq. 30, 32");
    d.key("state_noise", &ImperfectionsKeys::state_noise).doc("eq. 30");
    d.key("force_noise", &ImperfectionsKeys::force_noise).doc("eq. 32");
    d.key("torque_bias", &ImperfectionsKeys::torque_bias).doc("τ = a τ^d + b, eq. 31");
    d.key("torque_noise", &ImperfectionsKeys::torque_noise).doc("eq. 31");
    d.key("static_friction", &ImperfectionsKeys::static_friction).doc("eq. 31");
    d.key("viscous_friction", &ImperfectionsKeys::viscous_friction).doc("eq. 31");
    d.key("actuation_delay", &ImperfectionsKeys::actuation_delay).doc("eq. 31");
    d.key("ocp_delay", &ImperfectionsKeys::ocp_delay).doc("eq. 33a");
  }
};

struct PidKeys {
  bool enabled = true;
  double kp = PidGains{}.kp, ki = PidGains{}.ki, kd = PidGains{}.kd;
  static void declare(Declaration<PidKeys>& d) {
    d.key("enabled", &PidKeys::enabled).doc("the low-level PID on (not an imperfection)");
    d.key("kp", &PidKeys::kp).bounds(non_negative()).doc("K_P of eq. 33");
    d.key("ki", &PidKeys::ki).bounds(non_negative()).doc("K_I");
    d.key("kd", &PidKeys::kd).bounds(non_negative()).doc("K_D");
  }
};

struct PlantKeys {
  double low_level_rate_hz = 1000.0;
  ImperfectionsKeys imperfections;
  PidKeys pid;
  static void declare(Declaration<PlantKeys>& d) {
    d.key("low_level_rate_hz", &PlantKeys::low_level_rate_hz)
        .bounds(positive())
        .unit("Hz")
        .doc("rate of the low-level torque PID");
    d.key("imperfections", &PlantKeys::imperfections)
        .doc("sensing and actuation imperfections; every table on by default");
    d.key("pid", &PlantKeys::pid).doc("the low-level torque controller (eq. 33)");
  }
};

}  // namespace

KeyList imperfection_keys() {
  return keys<PlantKeys>();
}

Result<ImperfectionSettings> read_imperfections(const ConfigView& plant, int nv) {
  const PlantKeys k = FFMPC_TRY(parse<PlantKeys>(plant));
  const ImperfectionsKeys& im = k.imperfections;
  const auto on = [&](const auto& table) { return im.enabled && table.enabled; };
  ImperfectionSettings settings;
  settings.low_level_rate_hz = k.low_level_rate_hz;
  // Sensing, eq. (30) and (32).
  settings.sensing.delay_cycles = on(im.sensing_delay) ? im.sensing_delay.keys.cycles : 0;
  settings.sensing.state_noise.reset();
  if (on(im.state_noise)) {
    settings.sensing.state_noise =
        StateNoise{im.state_noise.keys.sigma_q, im.state_noise.keys.sigma_v};
  }
  settings.sensing.force_noise.reset();
  if (on(im.force_noise)) settings.sensing.force_noise = ForceNoise{im.force_noise.keys.sigma};
  // Actuation, eq. (31).
  settings.actuation.bias.reset();
  if (on(im.torque_bias)) {
    const TorqueBiasKeys& b = im.torque_bias.keys;
    settings.actuation.bias = TorqueBias{{b.scale[0], b.scale[1]}, {b.offset[0], b.offset[1]}};
  }
  const std::optional<ConfigView> imperfections = FFMPC_TRY(plant.optional_table("imperfections"));
  std::optional<ConfigView> noise_view;
  if (imperfections) noise_view = FFMPC_TRY(imperfections->optional_table("torque_noise"));
  Eigen::VectorXd sigma_tau;
  if (const auto& sigma = im.torque_noise.keys.sigma) {
    if (sigma->size() != nv) {
      return std::unexpected(noise_view->error(
          "sigma", fmt::format("needs one value per joint ({}), got {}", nv, sigma->size())));
    }
    sigma_tau = *sigma;
  } else if (on(im.torque_noise)) {
    if (nv != 6) {
      const Error missing(ErrorKind::config,
                          fmt::format("[plant.imperfections.torque_noise] needs 'sigma' (one value "
                                      "per joint, {}): the default is for the 6-DoF iiwa",
                                      nv));
      return std::unexpected(noise_view ? noise_view->locate(missing, "sigma")
                                        : plant.locate(missing, "imperfections"));
    }
    sigma_tau = reference_torque_noise();
  }
  settings.actuation.noise.reset();
  if (on(im.torque_noise)) settings.actuation.noise = TorqueNoise{sigma_tau};
  settings.actuation.static_friction.reset();
  if (on(im.static_friction)) {
    settings.actuation.static_friction =
        StaticFriction{im.static_friction.keys.coefficient, im.static_friction.keys.sharpness};
  }
  settings.actuation.viscous_friction.reset();
  if (on(im.viscous_friction)) {
    settings.actuation.viscous_friction = ViscousFriction{im.viscous_friction.keys.coefficient};
  }
  settings.actuation.delay_cycles = on(im.actuation_delay) ? im.actuation_delay.keys.cycles : 0;
  // OCP resolution delay, eq. (33a).
  settings.ocp_delay.reset();
  if (on(im.ocp_delay)) settings.ocp_delay = OcpDelay{im.ocp_delay.keys.delay_ms * 1e-3};
  // Low-level torque controller, eq. (33). Not an imperfection: the master switch leaves it alone.
  settings.pid.reset();
  if (k.pid.enabled) settings.pid = PidGains{k.pid.kp, k.pid.ki, k.pid.kd};
  return settings;
}

}  // namespace ffmpc::plant
