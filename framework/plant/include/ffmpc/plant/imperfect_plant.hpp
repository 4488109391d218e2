#pragma once
// A Plant as the controller meets it (Fig. 2 of the paper): the desired torque τ^d reaches the
// low-level torque controller after the OCP resolution delay δ_o; that controller (eq. 33, or a
// plain pass-through without PID) runs at its own rate and outputs τ^m; the actuation (eq. 31)
// turns τ^m into the applied torque τ̂; the plant steps; the sensing (eq. 30, 32) delivers a
// delayed, noisy measurement. All randomness comes from one generator seeded at each reset.
// With a SafetyLayer (plant/safety.hpp) the desired torque is admitted by it first, and the
// torque handed to the plant, τ̂, is the one it let through. With a SafeTorque the plant can
// apply its safe torque g(q̂) - d v̂ on request (a controller's safe hold, docs/protocol.md).
// External pushes ([[plant.disturbance]], plant/disturbance.hpp) go to the plant beside τ̂, not
// through it.

#include <cstdint>
#include <memory>
#include <optional>

#include "ffmpc/core/error.hpp"
#include "ffmpc/plant/actuation.hpp"
#include "ffmpc/plant/disturbance.hpp"
#include "ffmpc/plant/plant.hpp"
#include "ffmpc/plant/random.hpp"
#include "ffmpc/plant/safety.hpp"
#include "ffmpc/plant/sensing.hpp"
#include "ffmpc/plant/torque_pid.hpp"

namespace ffmpc::plant {

struct OcpDelay {
  double seconds = 5e-3;  // δ_o; rounded to whole plant cycles (must be close to a multiple)
};

struct ImperfectionSettings {
  SensingSettings sensing;
  ActuationSettings actuation;
  // δ_o of eq. (33a), the paper's model. The reference code computed it but discarded the result,
  // so it had no effect there: std::nullopt reproduces that.
  std::optional<OcpDelay> ocp_delay;
  // std::nullopt: no low-level torque feedback, τ^m = τ^d (the paper's "without PID").
  std::optional<PidGains> pid = PidGains{};
  // Rate of the low-level loop; τ^m is held between its cycles. Must divide the plant's rate.
  double low_level_rate_hz = 1000.0;
};

class ImperfectPlant {
 public:
  // Checks the settings against the plant (sizes, rates, delays, the frames it can push). A safety
  // layer needs the safe torque (its safe mode applies it).
  [[nodiscard]] static Result<ImperfectPlant> create(std::unique_ptr<Plant> plant,
                                                     const ImperfectionSettings& settings,
                                                     std::optional<SafetyLayer> safety = {},
                                                     std::optional<SafeTorque> safe_torque = {},
                                                     Disturbances disturbances = {});

  [[nodiscard]] int nq() const { return plant_->nq(); }
  [[nodiscard]] int nv() const { return plant_->nv(); }
  [[nodiscard]] double rate_hz() const { return plant_->rate_hz(); }
  [[nodiscard]] const ImperfectionSettings& settings() const { return settings_; }

  // Resets the plant to (q0, v0) and every imperfection to its initial state, reseeds the
  // generator and draws this run's actuation bias, then takes the first measurement.
  [[nodiscard]] Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
                             const Eigen::Ref<const Eigen::VectorXd>& v0, std::uint64_t seed);
  // One plant cycle with the controller's current desired torque τ^d (size nv).
  void step(const Eigen::Ref<const Eigen::VectorXd>& desired_torque);
  // One plant cycle with the safe torque at the measured state, past the low-level controller and
  // the actuation (as the safety layer's safe mode), clamped by the layer; the low level starts
  // afresh at the next step(). Needs has_safe_torque().
  void step_safe_hold();
  [[nodiscard]] bool has_safe_torque() const { return safe_.has_value(); }
  // The safe torque g(q) - d v at (q, v), written to tau. Needs has_safe_torque().
  void safe_torque(const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> tau);

  // What the controller sees: q̂, v̂, λ̂ (eq. 30, 32) and τ̂ (eq. 31).
  [[nodiscard]] const Measurement& measurement() const { return measurement_; }
  // The plant's true state, for logs and metrics.
  [[nodiscard]] const PlantState& true_state() const { return plant_->state(); }
  // τ^d after δ_o, as the low-level controller last received it.
  [[nodiscard]] const Eigen::VectorXd& delayed_desired_torque() const { return delayed_desired_; }
  // τ^m, the low-level controller's output held over its cycle.
  [[nodiscard]] const Eigen::VectorXd& motor_torque() const { return motor_; }
  // τ̂, the torque applied in the last cycle (equal to measurement().tau): after the safety
  // layer, when there is one.
  [[nodiscard]] const Eigen::VectorXd& applied_torque() const { return measurement_.tau; }
  // The torque the safety layer was given in the last cycle (the actuation's output, or the safe
  // torque): applied_torque() where no limit acted.
  [[nodiscard]] const Eigen::VectorXd& requested_torque() const { return requested_; }
  [[nodiscard]] const std::optional<SafetyLayer>& safety() const { return safety_; }
  [[nodiscard]] const ActuationModel& actuation() const { return actuation_; }
  // The pushes; force() and torque() are those of the last cycle (zero without any).
  [[nodiscard]] const Disturbances& disturbances() const { return disturbances_; }
  [[nodiscard]] int ocp_delay_cycles() const { return ocp_delay_.delay(); }
  [[nodiscard]] int low_level_divider() const { return low_level_divider_; }

  [[nodiscard]] Plant& plant() { return *plant_; }
  [[nodiscard]] const Plant& plant() const { return *plant_; }

 private:
  ImperfectPlant(std::unique_ptr<Plant> plant, const ImperfectionSettings& settings,
                 int low_level_divider, int ocp_delay_cycles, std::optional<SafetyLayer> safety,
                 std::optional<SafeTorque> safe_torque, Disturbances disturbances);
  // τ^d through the OCP delay, the low-level controller and the actuation into measurement_.tau.
  void low_level(const Eigen::Ref<const Eigen::VectorXd>& desired_torque);
  // measurement_.tau through the safety layer's clamp to the plant, then the next measurement.
  void apply();

  std::unique_ptr<Plant> plant_;
  ImperfectionSettings settings_;
  int low_level_divider_;
  Rng rng_{0};
  SensingModel sensing_;
  ActuationModel actuation_;
  std::optional<TorquePid> pid_;
  DelayLine ocp_delay_;
  Measurement measurement_;
  Eigen::VectorXd delayed_desired_;
  Eigen::VectorXd motor_;
  Eigen::VectorXd requested_;
  std::optional<SafetyLayer> safety_;
  std::optional<SafeTorque> safe_;
  Disturbances disturbances_;
  std::int64_t cycle_ = 0;
  bool low_level_started_ = false;  // the delay lines are filled with the first command
};

}  // namespace ffmpc::plant
