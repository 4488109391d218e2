#pragma once
// Cost terms on a frame of the robot (eq. 25.4, 25.5 and the study's tool orientation), read
// from the kinematics the Dynamics computed at (q, v) (signals.hpp): nothing is recomputed but
// the frame's own placement.
//   FrameTranslation  r = p(q) - p_bar(t)                (world, 3; reference p_bar, 3)
//   FrameRotation     r = log3(R_bar^T R(q))             (3; reference R_bar, 9 numbers,
//                                                         column-major); same value and norm
//                                                         as log3(R^T R_bar) up to the sign
//   FrameVelocity     r = v_frame(q, v) - v_bar          (6, [linear; angular] in
//                                                         LOCAL_WORLD_ALIGNED or WORLD;
//                                                         reference v_bar, 6, default 0)
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/cost.hpp"

namespace ffmpc::ocp {

class FrameTranslation final : public Cost {
 public:
  explicit FrameTranslation(multibody::FrameId frame);
  [[nodiscard]] multibody::FrameId frame() const { return frame_; }

  [[nodiscard]] Status check(const SignalLayout& layout) const override;
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const override;
  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
  // The q Jacobian chain and the kinematics' joint Jacobians (the frame Jacobian).
  [[nodiscard]] DerivativeNeeds derivative_needs() const override {
    return DerivativeNeeds::of({Signal::q}, true);
  }

 private:
  multibody::FrameId frame_;
};

class FrameRotation final : public Cost {
 public:
  explicit FrameRotation(multibody::FrameId frame);
  [[nodiscard]] multibody::FrameId frame() const { return frame_; }
  void set_rotation_reference(const Eigen::Matrix3d& R_bar);

  [[nodiscard]] Status check(const SignalLayout& layout) const override;
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const override;
  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
  // The q Jacobian chain and the kinematics' joint Jacobians (the frame Jacobian).
  [[nodiscard]] DerivativeNeeds derivative_needs() const override {
    return DerivativeNeeds::of({Signal::q}, true);
  }

 private:
  multibody::FrameId frame_;
};

class FrameVelocity final : public Cost {
 public:
  // reference: local_world_aligned (default) or world.
  FrameVelocity(multibody::FrameId frame, multibody::ReferenceFrame reference);
  [[nodiscard]] multibody::FrameId frame() const { return frame_; }
  [[nodiscard]] multibody::ReferenceFrame reference_frame() const { return rf_; }

  [[nodiscard]] Status check(const SignalLayout& layout) const override;
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const override;
  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
  // The q and v chains and the kinematics' joint Jacobians (the velocity derivatives).
  [[nodiscard]] DerivativeNeeds derivative_needs() const override {
    return DerivativeNeeds::of({Signal::q, Signal::v}, true);
  }

 private:
  multibody::FrameId frame_;
  multibody::ReferenceFrame rf_;
};

// SO(3) logarithm (rotation vector of R) and the inverse of its right Jacobian: for a small
// rotation xi in the body, log3(R exp(xi)) = log3(R) + jlog3(log3(R)) xi + O(|xi|^2).
[[nodiscard]] Eigen::Vector3d log3(const Eigen::Matrix3d& R);
[[nodiscard]] Eigen::Matrix3d jlog3(const Eigen::Vector3d& omega);

}  // namespace ffmpc::ocp
