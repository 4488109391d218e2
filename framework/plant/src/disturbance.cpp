#include "ffmpc/plant/disturbance.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace ffmpc::plant {
namespace {

// A salt for the disturbances' generator: their draws never share the imperfections' sequence.
constexpr std::uint64_t kDisturbanceStream = 0x9e3779b97f4a7c15ULL;
constexpr double kTimeTolerance = 1e-9;  // s

// `duration = 0.1` (s), or a range [min, max] drawn per push.
struct Duration {
  double min = 0.0, max = 0.0;
};

}  // namespace
}  // namespace ffmpc::plant

template <>
struct ffmpc::ValueTraits<ffmpc::plant::Duration> {
  static std::string type(const KeyRule&) { return "float or float[2]"; }
  static std::string text(const plant::Duration& d) {
    return fmt::format("[{}, {}]", detail::toml_number(d.min), detail::toml_number(d.max));
  }
  static Result<plant::Duration> read(const ConfigView& v, const KeyRule& r,
                                      const plant::Duration*) {
    if (auto one = v.get_double(r.name, positive())) return plant::Duration{*one, *one};
    if (auto range = v.get_doubles(r.name, positive());
        range && range->size() == 2 && (*range)[0] <= (*range)[1]) {
      return plant::Duration{(*range)[0], (*range)[1]};
    }
    return std::unexpected(
        v.error(r.name, "needs a time > 0 (s) or a range [min, max] (s) with 0 < min <= max"));
  }
};

namespace ffmpc::plant {
namespace {

// One [[plant.disturbance]]: a fixed force, or a random one (magnitude, direction, cone_deg).
struct DisturbanceKeys {
  std::string frame;
  double start = 0.0, period = 0.0, cone_deg = 0.0;
  Duration duration;
  std::optional<Eigen::Vector3d> force, direction, torque;
  std::optional<std::vector<double>> magnitude;
  static void declare(Declaration<DisturbanceKeys>& d) {
    d.key("frame", &DisturbanceKeys::frame).required().doc("the frame (or link) pushed");
    d.key("start", &DisturbanceKeys::start)
        .required()
        .bounds(non_negative())
        .unit("s")
        .doc("the first push's start");
    d.key("duration", &DisturbanceKeys::duration)
        .required()
        .unit("s")
        .doc("a push's length, or [min, max] drawn per push");
    d.key("period", &DisturbanceKeys::period)
        .bounds(non_negative())
        .unit("s")
        .doc("the pushes' period; 0: once");
    d.key("force", &DisturbanceKeys::force).unit("N").doc("a fixed force, world axes");
    d.key("magnitude", &DisturbanceKeys::magnitude)
        .bounds(non_negative())
        .unit("N")
        .doc("a random force's [min, max] magnitude");
    d.key("direction", &DisturbanceKeys::direction).doc("a random force's mean direction");
    d.key("cone_deg", &DisturbanceKeys::cone_deg)
        .bounds(in(0.0, 180.0))
        .unit("deg")
        .doc("a random force's directions: uniform in this cone about `direction`");
    d.key("torque", &DisturbanceKeys::torque).unit("N m").doc("a torque, world axes");
  }
};

Result<DisturbanceSettings> read_one(const ConfigView& view, const multibody::Model& model) {
  const DisturbanceKeys k = FFMPC_TRY(parse<DisturbanceKeys>(view));
  DisturbanceSettings d;
  auto id = model.frame_id(k.frame);
  if (!id) return std::unexpected(view.locate(std::move(id.error()), "frame"));
  d.frame_name = k.frame;
  d.frame = *id;
  d.start = k.start;
  d.duration = k.duration.min;
  d.duration_max = k.duration.max;
  if (k.period != 0.0 && !(k.period > d.duration_max)) {
    return std::unexpected(view.error(
        "period", fmt::format("must be 0 (once) or longer than duration = {} s", d.duration_max)));
  }
  d.period = k.period;
  if (k.force.has_value() == k.magnitude.has_value()) {
    return std::unexpected(
        view.error("force",
                   "give either force = [x, y, z] or a random magnitude = [min, max] "
                   "(with direction and cone_deg), not both or neither"));
  }
  if (k.force) {
    if (k.direction || view.has("cone_deg")) {
      return std::unexpected(view.error(k.direction ? "direction" : "cone_deg",
                                        "is for a random force (magnitude), not a fixed one"));
    }
    d.force = *k.force;
  } else {
    const std::vector<double>& m = *k.magnitude;
    if (m.size() != 2 || !(m[0] <= m[1])) {
      return std::unexpected(view.error("magnitude", "needs [min, max] N with min <= max"));
    }
    if (!k.direction) return std::unexpected(view.error("direction", "is needed by magnitude"));
    if (!(k.direction->norm() > 0.0)) {
      return std::unexpected(view.error("direction", "must not be zero"));
    }
    d.random =
        RandomForce{m[0], m[1], k.direction->normalized(), k.cone_deg * std::numbers::pi / 180.0};
  }
  if (k.torque) d.torque = *k.torque;
  FFMPC_TRY(view.finish());
  return d;
}

// A unit vector uniform on the spherical cap of half angle `cone` about `axis`.
Eigen::Vector3d draw_direction(const RandomForce& r, Rng& rng) {
  const double cos_theta = 1.0 - rng.uniform01() * (1.0 - std::cos(r.cone_rad));
  const double phi = 2.0 * std::numbers::pi * rng.uniform01();
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const Eigen::Vector3d u = r.direction.unitOrthogonal();
  const Eigen::Vector3d w = r.direction.cross(u);
  return cos_theta * r.direction + sin_theta * (std::cos(phi) * u + std::sin(phi) * w);
}

}  // namespace

KeyList disturbance_keys() {
  return keys<DisturbanceKeys>();
}

Result<std::vector<DisturbanceSettings>> read_disturbances(const ConfigView& plant,
                                                           const multibody::Model& model) {
  auto views = plant.tables("disturbance");
  if (!views) return std::unexpected(views.error());
  std::vector<DisturbanceSettings> out;
  out.reserve(views->size());
  for (const ConfigView& view : *views) {
    auto d = read_one(view, model);
    if (!d) return std::unexpected(d.error());
    out.push_back(std::move(*d));
  }
  return out;
}

Disturbances::Disturbances(std::vector<DisturbanceSettings> settings)
    : settings_(std::move(settings)),
      drawn_push_(settings_.size(), -1),
      drawn_force_(settings_.size(), Eigen::Vector3d::Zero()),
      drawn_duration_(settings_.size(), 0.0) {}

void Disturbances::reset(std::uint64_t seed) {
  rng_ = Rng(seed ^ kDisturbanceStream);
  std::fill(drawn_push_.begin(), drawn_push_.end(), -1);
  force_.setZero();
  torque_.setZero();
  active_ = false;
}

void Disturbances::apply(double t, Plant& plant) {
  force_.setZero();
  torque_.setZero();
  active_ = false;
  for (std::size_t i = 0; i < settings_.size(); ++i) {
    const DisturbanceSettings& d = settings_[i];
    // Times within kTimeTolerance are one time: a plant's clock is a cycle count times its
    // period, so 2.0 - 1.8 must not leave a 0.2 s push one cycle longer.
    const double elapsed = t - d.start + kTimeTolerance;
    if (elapsed < 0.0) continue;
    const std::int64_t push =
        d.period > 0.0 ? static_cast<std::int64_t>(std::floor(elapsed / d.period)) : 0;
    const double since = elapsed - static_cast<double>(push) * d.period;
    // A push's random values are drawn at its first cycle, the force before the duration.
    if (drawn_push_[i] != push) {
      if (d.random) {
        const double magnitude = rng_.uniform(d.random->magnitude_min, d.random->magnitude_max);
        drawn_force_[i] = magnitude * draw_direction(*d.random, rng_);
      }
      drawn_duration_[i] =
          d.duration_max > d.duration ? rng_.uniform(d.duration, d.duration_max) : d.duration;
      drawn_push_[i] = push;
    }
    if (!(since < drawn_duration_[i])) continue;
    const Eigen::Vector3d& force = d.random ? drawn_force_[i] : d.force;
    plant.apply_external_wrench(d.frame, force, d.torque);
    force_ += force;
    torque_ += d.torque;
    active_ = true;
  }
}

}  // namespace ffmpc::plant
