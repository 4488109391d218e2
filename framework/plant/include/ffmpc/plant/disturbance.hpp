#pragma once
// External pushes on the robot ([[plant.disturbance]]): a force (and a torque) in world axes on a
// link or frame of the model, over a time window, once or periodically. They reach the plant
// through Plant::apply_external_wrench, never through the motor torques, so neither the torque
// sensor, the PID nor the safety layer sees them.
//   [[plant.disturbance]]
//   frame = "contact"            # a link or frame of the robot model
//   start = 2.0                  # s
//   duration = 0.1               # s (> 0), or [min, max]: uniform per push, from the plant seed
//   period = 0.0                 # s; > duration repeats the push every period from start
//   force = [0.0, 20.0, 0.0]     # N, world axes, at the frame's origin ...
//   magnitude = [10.0, 30.0]     # ... or a random force: |f| uniform in [min, max] N,
//   direction = [0.0, 1.0, 0.0]  #     its direction uniform in the cone of half angle cone_deg
//   cone_deg = 30.0              #     about `direction` (one draw per push, from the plant seed)
//   torque = [0.0, 0.0, 0.0]     # N·m, world axes (default zero)
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/plant/plant.hpp"
#include "ffmpc/plant/random.hpp"

namespace ffmpc::plant {

struct RandomForce {
  double magnitude_min = 0.0;  // N
  double magnitude_max = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit
  double cone_rad = 0.0;                                 // half angle
};

struct DisturbanceSettings {
  std::string frame_name;
  multibody::FrameId frame;
  double start = 0.0;                               // s
  double duration = 0.0;                            // s; the minimum when random
  double duration_max = 0.0;                        // s; > duration: drawn per push
  double period = 0.0;                              // s; 0: once
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, world axes, when `random` is not set
  std::optional<RandomForce> random;
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N·m, world axes
};

// Every [[plant.disturbance]] of [plant] (none when absent), each checked against the model.
// The declaration of a [[plant.disturbance]]'s keys.
[[nodiscard]] KeyList disturbance_keys();
[[nodiscard]] Result<std::vector<DisturbanceSettings>> read_disturbances(
    const ConfigView& plant, const multibody::Model& model);

// The pushes of a run: which act at a time, with which wrench.
class Disturbances {
 public:
  Disturbances() = default;
  explicit Disturbances(std::vector<DisturbanceSettings> settings);

  [[nodiscard]] bool empty() const { return settings_.empty(); }
  [[nodiscard]] const std::vector<DisturbanceSettings>& settings() const { return settings_; }

  // Forgets the pushes drawn so far; random ones are drawn from a generator of their own seeded
  // with `seed`, so adding a disturbance leaves the imperfections' draws unchanged.
  void reset(std::uint64_t seed);
  // Hands the wrench of every push active at time t (the start of the coming step) to the plant,
  // and keeps their sums (force() and torque(), over all frames) for the log.
  void apply(double t, Plant& plant);

  [[nodiscard]] const Eigen::Vector3d& force() const { return force_; }
  [[nodiscard]] const Eigen::Vector3d& torque() const { return torque_; }
  // Whether a push acted in the last apply.
  [[nodiscard]] bool active() const { return active_; }

 private:
  std::vector<DisturbanceSettings> settings_;
  std::vector<std::int64_t> drawn_push_;  // per disturbance: index of the push last drawn
  std::vector<Eigen::Vector3d> drawn_force_;
  std::vector<double> drawn_duration_;
  Rng rng_{0};
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_ = Eigen::Vector3d::Zero();
  bool active_ = false;
};

}  // namespace ffmpc::plant
