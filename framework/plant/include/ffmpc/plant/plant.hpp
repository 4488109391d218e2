#pragma once
// The Plant trait: what a simulated or real robot offers the control loop. A plant steps at its own
// fixed rate (2 kHz in the study), takes one motor torque per joint, and reports its true state.
// Imperfect sensing and actuation are not the plant's business: ImperfectPlant wraps any Plant.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::plugin {
class Registry;
}  // namespace ffmpc::plugin

namespace ffmpc::plant {

// The true state after a step (or a reset), in world axes.
struct PlantState {
  double time = 0.0;  // s since the last reset
  Eigen::VectorXd q;
  Eigen::VectorXd v;
  // Total force the environment exerts on the contact link (normal and friction parts).
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();
  // Unit direction along which `normal_force` is measured (world z by default).
  Eigen::Vector3d force_axis = Eigen::Vector3d::UnitZ();
  // force_axis · contact_force: the scalar contact force the task and the metrics use.
  double normal_force = 0.0;
  // Origin of the contact frame.
  Eigen::Vector3d contact_position = Eigen::Vector3d::Zero();
  // What the force sensor reads (world axes) when a plant models a sensor that does not read
  // contact_force, e.g. a fault; nullopt: it reads contact_force. The sensing (eq. 32) delays and
  // noises this reading; logs and metrics keep the true force.
  std::optional<Eigen::Vector3d> sensed_force;
};

// What a plant factory gets besides its [plant] table: the robot as the controller models it
// (URDF with the configured joints locked), so that a simulator builds the same robot, and the
// registry the plant is made from, so that a plant wrapping another creates it by name.
struct PlantSetup {
  std::shared_ptr<const multibody::Model> model;
  multibody::FrameId contact_frame;
  const plugin::Registry* registry = nullptr;
};

class Plant {
 public:
  static constexpr std::string_view plugin_kind = "plant";
  static constexpr std::string_view config_table = "plant";
  // `plant` is the config's [plant] table; the factory reads its own keys there (and in its
  // sub-tables) and leaves the rest to the framework.
  using Factory = std::function<Result<std::unique_ptr<Plant>>(const ConfigView& plant,
                                                               const PlantSetup& setup)>;

  virtual ~Plant() = default;

  [[nodiscard]] virtual int nq() const = 0;
  // One motor per velocity degree of freedom: torques have size nv().
  [[nodiscard]] virtual int nv() const = 0;
  // The fixed stepping rate; step() advances time by 1 / rate_hz().
  [[nodiscard]] virtual double rate_hz() const = 0;

  // Puts the robot at (q0, v0) at time 0 without rebuilding the world; after a reset the same
  // torques give the same trajectory bit for bit. Fails on wrong sizes or non-finite values.
  [[nodiscard]] virtual Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                     const Eigen::Ref<const Eigen::VectorXd>& v0) = 0;
  // Applies `tau` (size nv()) for one period.
  virtual void step(const Eigen::Ref<const Eigen::VectorXd>& tau) = 0;
  [[nodiscard]] virtual const PlantState& state() const = 0;

  // External pushes (plant/disturbance.hpp). Whether the plant can apply a wrench on `frame` of
  // the model: an error saying why not (a real robot cannot; the default).
  [[nodiscard]] virtual Status check_external_wrench(multibody::FrameId frame) const;
  // Adds `force` at the frame's origin and `torque` (both world axes) for the next step() only;
  // called only for frames check_external_wrench accepted.
  virtual void apply_external_wrench(multibody::FrameId frame, const Eigen::Vector3d& force,
                                     const Eigen::Vector3d& torque);
};

}  // namespace ffmpc::plant
