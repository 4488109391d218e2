#pragma once
// Imperfect actuation, eq. (31): the torque applied to the robot (and measured by its joint torque
// sensors) is
//   τ̂ = a ⊙ τ^m(t - δ_a) + b - μ_s tanh(k v̂) - μ_v v̂ + ν_τ,
// with the bias (a, b) drawn once per run, sign() smoothed by tanh as the paper and the reference
// did, and ν_τ ~ N(0, diag(σ_τ²)) drawn every plant cycle.

#include <Eigen/Core>
#include <array>
#include <optional>

#include "ffmpc/plant/delay_line.hpp"
#include "ffmpc/plant/random.hpp"

namespace ffmpc::plant {

struct TorqueBias {
  // a ~ U[scale[0], scale[1]] and b ~ U[offset[0], offset[1]] per joint. The reference code had
  // b = 2 N·m on every joint (offset = {2, 2}); the paper's text says b ∈ [-2, 2].
  std::array<double, 2> scale = {0.8, 1.2};
  std::array<double, 2> offset = {2.0, 2.0};
};

struct StaticFriction {
  double coefficient = 1.0;  // μ_s, N·m
  double sharpness = 10.0;   // k in tanh(k v̂), s/rad
};

struct ViscousFriction {
  double coefficient = 0.5;  // μ_v, N·m·s/rad
};

struct TorqueNoise {
  Eigen::VectorXd sigma;  // σ_τ per joint, N·m
};

struct ActuationSettings {
  // δ_a in plant cycles. The paper applies δ_s (1 cycle) to τ^m as well; the reference code's
  // 1-cycle buffer resolved to no delay, which is delay_cycles = 0 here.
  int delay_cycles = 0;
  std::optional<TorqueBias> bias = TorqueBias{};
  std::optional<TorqueNoise> noise;  // the study's σ_τ: reference_torque_noise()
  std::optional<StaticFriction> static_friction = StaticFriction{};
  std::optional<ViscousFriction> viscous_friction = ViscousFriction{};
};

// The study's σ_τ for the 6-DoF iiwa: [0.03, 0.03, 0.02, 0.02, 0.01, 0.01] N·m.
[[nodiscard]] Eigen::VectorXd reference_torque_noise();

class ActuationModel {
 public:
  // Asserts that a noise σ, when present, has nv entries.
  ActuationModel(const ActuationSettings& settings, int nv);

  [[nodiscard]] const ActuationSettings& settings() const { return settings_; }
  [[nodiscard]] int nv() const { return nv_; }

  // Draws the bias of a new run (nv draws for a, then nv for b, when the bias is on) and empties
  // the delay line, which fills with the first motor torque applied.
  void reset(Rng& rng);
  // a and b of this run (ones and zeros when the bias is off).
  [[nodiscard]] const Eigen::VectorXd& scale() const { return scale_; }
  [[nodiscard]] const Eigen::VectorXd& offset() const { return offset_; }

  // Eq. (31) for one plant cycle: `motor_torque` is τ^m, `measured_velocity` v̂; writes τ̂.
  // Draws nv normals when the torque noise is on.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& motor_torque,
             const Eigen::Ref<const Eigen::VectorXd>& measured_velocity, Rng& rng,
             Eigen::Ref<Eigen::VectorXd> applied_torque);

 private:
  ActuationSettings settings_;
  int nv_;
  Eigen::VectorXd scale_;
  Eigen::VectorXd offset_;
  DelayLine delay_;
  bool delay_primed_ = false;
};

}  // namespace ffmpc::plant
