#pragma once
// Imperfect sensing, eq. (30) and (32): the measurement at cycle k is the true sample of cycle
// k - δ_s plus zero-mean Gaussian noise on q, v and the contact force (the plant's sensed_force
// where it has one).

#include <Eigen/Core>
#include <optional>

#include "ffmpc/plant/delay_line.hpp"
#include "ffmpc/plant/plant.hpp"
#include "ffmpc/plant/random.hpp"

namespace ffmpc::plant {

// What the controller receives each plant cycle.
struct Measurement {
  double time = 0.0;  // the plant time at which the sample is delivered
  Eigen::VectorXd q;
  Eigen::VectorXd v;
  Eigen::VectorXd tau;  // τ̂ of eq. (31): the joint torque applied and measured in this cycle
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();
  double normal_force = 0.0;  // force_axis · contact_force, noise included
};

struct StateNoise {
  double sigma_q = 1e-3;  // rad
  double sigma_v = 1e-3;  // rad/s
};

struct ForceNoise {
  double sigma = 0.01;  // N, on each world component of the contact force
};

struct SensingSettings {
  // δ_s in plant cycles. 1 is the paper's value; the reference code's 1-cycle buffer returned the
  // sample just pushed, which is delay_cycles = 0 here.
  int delay_cycles = 1;
  std::optional<StateNoise> state_noise = StateNoise{};
  std::optional<ForceNoise> force_noise = ForceNoise{};
};

class SensingModel {
 public:
  SensingModel(const SensingSettings& settings, int nq, int nv);

  [[nodiscard]] const SensingSettings& settings() const { return settings_; }

  // The delay line starts full of `initial` (the robot rested there before time 0); `out` gets the
  // first measurement.
  void reset(const PlantState& initial, Rng& rng, Measurement& out);
  // Pushes the new true sample and writes the delayed, noisy one into `out` (all but `out.tau`).
  // Random draws, in this order: nq for q, nv for v (state noise on), 3 for the force (force noise
  // on).
  void sense(const PlantState& state, Rng& rng, Measurement& out);

 private:
  void pack(const PlantState& state);
  void unpack_with_noise(const Eigen::VectorXd& delayed, double time, Rng& rng,
                         Measurement& out) const;

  SensingSettings settings_;
  int nq_;
  int nv_;
  // One delayed vector [q, v, contact_force, force_axis] so that all signals share δ_s.
  DelayLine delay_;
  Eigen::VectorXd sample_;
};

}  // namespace ffmpc::plant
