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
#include <memory>
#include <string_view>

#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/cost.hpp"

namespace ffmpc::ocp {

// What the two terms on the frame's placement, r(q) of size 3, share (in the manner of
// Crocoddyl's residual models): the frame, the signal they read (q, through the node's shared
// frame Jacobian) and their data. Each term adds its residual (calc) and dr/dq (calc_diff, with
// set_q_jacobian).
class FramePlacementCost : public Cost {
 public:
  [[nodiscard]] multibody::FrameId frame() const { return frame_; }

  [[nodiscard]] Status check(const SignalLayout& layout) const final;
  [[nodiscard]] std::unique_ptr<CostData> make_data(const SignalLayout& layout) const final;
  // The q Jacobian chain and the kinematics' joint Jacobians (the frame Jacobian).
  [[nodiscard]] DerivativeNeeds derivative_needs() const final {
    return DerivativeNeeds::of({Signal::q}, true);
  }

 protected:
  // `who` names the term in check's errors (a string literal).
  FramePlacementCost(multibody::FrameId frame, int reference_size, std::string_view who);
  // data.R = dr/dq (3 x nv) placed through the q signal, and the columns it spans.
  static void set_q_jacobian(CostData& data, const Signals& signals,
                             const Eigen::Ref<const Eigen::MatrixXd>& dr_dq);

 private:
  multibody::FrameId frame_;
  std::string_view who_;
};

class FrameTranslation final : public FramePlacementCost {
 public:
  explicit FrameTranslation(multibody::FrameId frame);

  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
};

class FrameRotation final : public FramePlacementCost {
 public:
  explicit FrameRotation(multibody::FrameId frame);
  void set_rotation_reference(const Eigen::Matrix3d& R_bar);

  void calc(CostData& data, const Signals& signals) const override;
  void calc_diff(CostData& data, const Signals& signals) const override;
  [[nodiscard]] std::unique_ptr<Cost> clone() const override;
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
