#pragma once
// Dynamics: the discrete-time dynamics x_{k+1} = f(x_k, u_k) of one formulation (eq. 2c), and
// the node's signals (signals.hpp). A formulation plugin implements it.
//
// How to implement one:
//   class MyDynamics final : public ocp::Dynamics {
//     MyDynamics(...) : Dynamics(state, nu, dt, layout) {}   // layout: SignalLayout of signals.hpp
//     std::unique_ptr<DynamicsData> make_data() const override;  // a DynamicsData subclass with
//                                                                // the workspaces it needs
//     void calc(DynamicsData&, const ContactMode&, x, u) const override;
//     void calc_diff(DynamicsData&, const ContactMode&, x, u) const override;
//   };
// - calc writes d.xnext = f(x, u), every present signal's value, and sets
//   d.signals.model / d.signals.kinematics (kinematics at (q, v), see signals.hpp).
// - calc_diff is called after calc at the same (x, u) on the same data, and reuses what calc
//   computed (Crocoddyl's contract; the formulations reuse calc's aba through
//   multibody::compute_aba_derivatives_after_aba, and its contact kinematics). Every caller
//   honours it: Action::calc_diff (which runs calc first when the point differs), the solvers
//   through it, and tests and benchmarks that call a Dynamics directly call calc first. It may be
//   called again after the same calc with the same result. It writes d.Fx = df/dx (ndx x ndx),
//   d.Fu = df/du (ndx x nu), the Jacobian of every dense signal, and completes the kinematics
//   (joint Jacobians, kinematic derivatives).
// - Both run in the solver's hot loop: they must not allocate (all workspaces come from
//   make_data) and must not fail; sizes are checked by asserts.
// - The terminal node calls calc with u = 0, then calc_diff_terminal (below), whose default is
//   calc_diff: the solvers use the terminal node's cost model only, never its F_x, F_u.
#include <memory>

#include <Eigen/Core>

#include "ffmpc/ocp/signals.hpp"
#include "ffmpc/ocp/state.hpp"

namespace ffmpc::ocp {

// The contact mode of a node, set by the task: whether the contact is active and, for
// soft contact models, the anchor point p_c (world frame, eq. 16).
struct ContactMode {
  bool active = false;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();

  [[nodiscard]] bool operator==(const ContactMode& o) const {
    return active == o.active && anchor == o.anchor;
  }
};

class Dynamics;

struct DynamicsData {
  explicit DynamicsData(const Dynamics& dynamics);
  virtual ~DynamicsData() = default;
  DynamicsData(const DynamicsData&) = delete;
  DynamicsData& operator=(const DynamicsData&) = delete;

  Eigen::VectorXd xnext;  // f(x, u)
  Eigen::MatrixXd Fx;     // df/dx
  Eigen::MatrixXd Fu;     // df/du
  Signals signals;
};

class Dynamics {
 public:
  Dynamics(std::shared_ptr<const State> state, int nu, double dt, SignalLayout layout);
  virtual ~Dynamics() = default;

  [[nodiscard]] const State& state() const { return *state_; }
  [[nodiscard]] const std::shared_ptr<const State>& state_ptr() const { return state_; }
  [[nodiscard]] int nx() const { return state_->nx(); }
  [[nodiscard]] int ndx() const { return state_->ndx(); }
  [[nodiscard]] int nu() const { return nu_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] const SignalLayout& signal_layout() const { return layout_; }

  [[nodiscard]] virtual std::unique_ptr<DynamicsData> make_data() const;
  virtual void calc(DynamicsData& data, const ContactMode& contact,
                    const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& u) const = 0;
  virtual void calc_diff(DynamicsData& data, const ContactMode& contact,
                         const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& u) const = 0;
  // The terminal node's derivatives, after calc at (x, u) on the same data (the contract of
  // calc_diff): what its cost terms read (`needs`, the union of their derivative_needs): the
  // Jacobians of the dense signals it lists and, with needs.kinematics, the kinematics calc_diff
  // completes. F_x, F_u and the Jacobians it does not list may be left as they are. The default
  // runs calc_diff, right for every Dynamics; a formulation overrides it to skip the dynamics
  // derivatives that nothing reads there.
  virtual void calc_diff_terminal(DynamicsData& data, const ContactMode& contact,
                                  const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& u,
                                  const DerivativeNeeds& /*needs*/) const {
    calc_diff(data, contact, x, u);
  }

 private:
  std::shared_ptr<const State> state_;
  int nu_;
  double dt_;
  SignalLayout layout_;
};

}  // namespace ffmpc::ocp
