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

Result<Eigen::Vector3d> read_vector3(const ConfigView& view, std::string_view key) {
  auto values = view.get_doubles(key);
  if (!values) return std::unexpected(values.error());
  if (values->size() != 3) {
    return std::unexpected(
        view.error(key, fmt::format("needs 3 values (world x, y, z), got {}", values->size())));
  }
  return Eigen::Vector3d((*values)[0], (*values)[1], (*values)[2]);
}

Result<DisturbanceSettings> read_one(const ConfigView& view, const multibody::Model& model) {
  DisturbanceSettings d;
  auto frame = view.get_string("frame");
  if (!frame) return std::unexpected(frame.error());
  auto id = model.frame_id(*frame);
  if (!id) return std::unexpected(view.locate(std::move(id.error()), "frame"));
  d.frame_name = *frame;
  d.frame = *id;
  auto start = view.get_double("start", non_negative());
  if (!start) return std::unexpected(start.error());
  d.start = *start;
  // duration = 0.1 (s), or a range [min, max] drawn per push.
  if (auto one = view.get_double("duration", positive())) {
    d.duration = d.duration_max = *one;
  } else if (auto range = view.get_doubles("duration", positive());
             range && range->size() == 2 && (*range)[0] <= (*range)[1]) {
    d.duration = (*range)[0];
    d.duration_max = (*range)[1];
  } else {
    return std::unexpected(view.error(
        "duration", "needs a time > 0 (s) or a range [min, max] (s) with 0 < min <= max"));
  }
  auto period = view.get_double("period", 0.0, non_negative());
  if (!period) return std::unexpected(period.error());
  if (*period != 0.0 && !(*period > d.duration_max)) {
    return std::unexpected(view.error(
        "period", fmt::format("must be 0 (once) or longer than duration = {} s", d.duration_max)));
  }
  d.period = *period;
  const bool fixed = view.has("force");
  const bool random = view.has("magnitude");
  if (fixed == random) {
    return std::unexpected(
        view.error("force",
                   "give either force = [x, y, z] or a random magnitude = [min, max] "
                   "(with direction and cone_deg), not both or neither"));
  }
  if (fixed) {
    auto force = read_vector3(view, "force");
    if (!force) return std::unexpected(force.error());
    d.force = *force;
  } else {
    RandomForce r;
    auto magnitude = view.get_doubles("magnitude", non_negative());
    if (!magnitude) return std::unexpected(magnitude.error());
    if (magnitude->size() != 2 || !((*magnitude)[0] <= (*magnitude)[1])) {
      return std::unexpected(view.error("magnitude", "needs [min, max] N with min <= max"));
    }
    r.magnitude_min = (*magnitude)[0];
    r.magnitude_max = (*magnitude)[1];
    auto direction = read_vector3(view, "direction");
    if (!direction) return std::unexpected(direction.error());
    if (!(direction->norm() > 0.0)) {
      return std::unexpected(view.error("direction", "must not be zero"));
    }
    r.direction = direction->normalized();
    auto cone = view.get_double("cone_deg", 0.0, in(0.0, 180.0));
    if (!cone) return std::unexpected(cone.error());
    r.cone_rad = *cone * std::numbers::pi / 180.0;
    d.random = r;
  }
  if (view.has("torque")) {
    auto torque = read_vector3(view, "torque");
    if (!torque) return std::unexpected(torque.error());
    d.torque = *torque;
  }
  if (auto s = view.finish(); !s) return std::unexpected(s.error());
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
