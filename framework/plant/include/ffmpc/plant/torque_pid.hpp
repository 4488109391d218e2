#pragma once
// The robot's low-level joint torque controller, eq. (33): feed-forward of the desired torque τ^d
// plus PID feedback on the measured torque τ̂,
//   τ^m = τ^d - K_P e - K_I Σ e - K_D dτ̂/dt,   e = τ̂ - τ^d,
// with the derivative acting on τ̂ (not on e) and, as in the reference code, the integral a plain
// sum of e over the controller's cycles (K_I is per cycle, not per second). Against a torque
// clamp downstream (plant/safety.hpp) the integral is conditional: a joint whose torque was cut
// does not integrate an error that would push it further into the clamp (no wind-up).

#include <Eigen/Core>

namespace ffmpc::plant {

struct PidGains {
  // The reference's gains: K_P = 0.7 (0.07 with the torque-feedback controller),
  // K_I = 0.2 · 0.05, K_D = 1e-4 · 0.1.
  double kp = 0.7;
  double ki = 0.01;
  double kd = 1e-5;
};

class TorquePid {
 public:
  // `period` is the controller's cycle in s (1 ms at the study's 1 kHz).
  TorquePid(const PidGains& gains, int nv, double period);

  [[nodiscard]] const PidGains& gains() const { return gains_; }
  [[nodiscard]] double period() const { return period_; }

  // Zero integral; the first step takes its τ̂ as the previous one (no derivative kick).
  void reset();
  // `saturation` (optional, size nv): per joint +1 / -1 when the last applied torque was cut
  // from above / below, else 0 (SafetyLayer::saturation).
  void step(const Eigen::Ref<const Eigen::VectorXd>& desired_torque,
            const Eigen::Ref<const Eigen::VectorXd>& measured_torque,
            Eigen::Ref<Eigen::VectorXd> motor_torque, const Eigen::VectorXd* saturation = nullptr);

 private:
  PidGains gains_;
  double period_;
  Eigen::VectorXd error_;
  Eigen::VectorXd error_sum_;
  Eigen::VectorXd previous_measured_;
  bool started_ = false;
};

}  // namespace ffmpc::plant
