#pragma once
// Signals: the physical quantities of one shooting node, as functions of the formulation's own
// (x, u) (docs/architecture.md "One MPC node"). Cost terms are written once on signals and
// chained through the signal Jacobians, so every formulation reuses them unchanged (eq. 26).
//
// Conventions (a Dynamics fills them in calc / calc_diff; costs only read them):
// - z = (dx, du) is the node's tangent vector, of size nz = ndx + nu. Every signal Jacobian is
//   d(signal)/dz, a dense (dim x nz) matrix, column block [0, ndx) for x and [ndx, nz) for u.
// - Each signal has a fixed dimension for a given Dynamics (0 when the formulation does not have
//   it) and one of three structures, declared once in the SignalLayout:
//     absent     dim 0, or not defined by this formulation: a cost that reads it fails its check.
//     selection  the signal is a slice of z: value = z-block [offset, offset + dim) of (x, u),
//                Jacobian = identity there (not stored; chain() places it).
//     dense      an arbitrary function of (x, u): the Dynamics writes `jacobian` in calc_diff.
//                [col_begin, col_end) bounds its nonzero columns (e.g. [0, ndx) when the signal
//                depends on x only), which the costs use to skip zero blocks.
// - The signals and their layouts in the three formulations of the paper:
//     signal        classical (x=(q,v), u=tau)   torque_feedback (x=(q,v,tau), u=w) force_feedback
//     (x=(q,v,lambda), u=tau) q      nq     selection x[0, nq)           selection x[0, nq)
//     selection x[0, nq) v      nv     selection x[nq, nq+nv)       selection x[nq, nq+nv)
//     selection x[nq, nq+nv) tau    nv     selection u                  selection x[nq+nv, ..)
//     selection u lambda nc     dense (rigid KKT dual, eq.5b) dense, x only (eq. 10b) selection
//     x[nq+nv, ..) lambda_rate   absent                       absent dense (eq. 18) w      nu
//     absent                       selection u                          absent
//   nc is 0 (free space), 1 (normal force) or 3; lambda is expressed at the contact frame in
//   LOCAL_WORLD_ALIGNED axes, components selected by `contact.axes` (1D: the z axis). When the
//   node's contact is inactive a formulation sets lambda (and its rate) and their Jacobians to 0.
// - `kinematics` is the multibody Data on which the Dynamics evaluated the robot at (q, v):
//     after calc:      joint placements and joint velocities (forward kinematics at (q, v)), so
//                      a cost gets a frame placement p(q), R(q) and a frame velocity without
//                      recomputing the kinematics;
//     after calc_diff: additionally the joint Jacobians at q (frame Jacobians follow from them)
//                      and the kinematic derivatives of the joint velocities at (q, v).
//   Costs may update frame-level entries of it (their frame's placement), never joint-level ones.
#include <array>
#include <cassert>
#include <cstdint>
#include <initializer_list>

#include <Eigen/Core>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::ocp {

enum class Signal : std::uint8_t { q, v, tau, lambda, lambda_rate, w };
inline constexpr std::size_t kSignalCount = 6;

[[nodiscard]] constexpr const char* to_string(Signal s) {
  constexpr std::array<const char*, kSignalCount> names = {"q",      "v",           "tau",
                                                           "lambda", "lambda_rate", "w"};
  return names[static_cast<std::size_t>(s)];
}

enum class SignalStructure : std::uint8_t { absent, selection, dense };

struct SignalShape {
  SignalStructure structure = SignalStructure::absent;
  int dim = 0;
  int offset = 0;     // selection: first column of z
  int col_begin = 0;  // dense: nonzero columns of the Jacobian
  int col_end = 0;

  [[nodiscard]] static SignalShape absent() { return {}; }
  [[nodiscard]] static SignalShape selection(int dim, int offset) {
    return {SignalStructure::selection, dim, offset, offset, offset + dim};
  }
  [[nodiscard]] static SignalShape dense(int dim, int col_begin, int col_end) {
    return {SignalStructure::dense, dim, 0, col_begin, col_end};
  }
};

// The contact the force signal lambda refers to: a frame of the multibody model, and which
// LOCAL_WORLD_ALIGNED axes lambda's components are (1D normal force: {2}; 3D: {0, 1, 2}).
struct ContactFrame {
  multibody::FrameId frame{};
  int naxes = 0;  // == dim(lambda); 0 without contact
  std::array<int, 3> axes = {0, 1, 2};
};

struct SignalLayout {
  int ndx = 0;
  int nu = 0;
  std::array<SignalShape, kSignalCount> shapes{};
  ContactFrame contact{};

  [[nodiscard]] int nz() const { return ndx + nu; }
  [[nodiscard]] const SignalShape& operator[](Signal s) const {
    return shapes[static_cast<std::size_t>(s)];
  }
  [[nodiscard]] SignalShape& operator[](Signal s) { return shapes[static_cast<std::size_t>(s)]; }
  [[nodiscard]] bool has(Signal s) const {
    return (*this)[s].structure != SignalStructure::absent && (*this)[s].dim > 0;
  }
};

// What a cost term reads in calc_diff beyond what calc left on the node (the signals' values and
// the forward kinematics at (q, v)): the Jacobians of some signals (only a dense signal's is
// computed by the Dynamics; a selection's is the identity chain() places) and the kinematics that
// calc_diff completes (the joint Jacobians at q in `Signals::kinematics`, header comment). A
// terminal node asks its Dynamics for no more than the union over its active terms
// (Dynamics::calc_diff_terminal); the default of a term is everything.
struct DerivativeNeeds {
  std::uint8_t jacobians = 0;  // bit i: the Jacobian of Signal(i)
  bool kinematics = false;

  [[nodiscard]] static constexpr DerivativeNeeds all() { return {0xff, true}; }
  [[nodiscard]] static constexpr DerivativeNeeds none() { return {}; }
  [[nodiscard]] static constexpr DerivativeNeeds of(std::initializer_list<Signal> signals,
                                                    bool kinematics) {
    DerivativeNeeds n{0, kinematics};
    for (Signal s : signals) {
      n.jacobians |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
    }
    return n;
  }
  [[nodiscard]] constexpr bool jacobian(Signal s) const {
    return (jacobians >> static_cast<unsigned>(s)) & 1u;
  }
  // Whether it asks for the Jacobian of a signal that is dense in `layout` (one the Dynamics
  // computes in calc_diff).
  [[nodiscard]] bool dense_jacobian(const SignalLayout& layout) const {
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      const auto s = static_cast<Signal>(i);
      if (jacobian(s) && layout.has(s) && layout[s].structure == SignalStructure::dense) {
        return true;
      }
    }
    return false;
  }
  constexpr DerivativeNeeds& operator|=(const DerivativeNeeds& o) {
    jacobians |= o.jacobians;
    kinematics = kinematics || o.kinematics;
    return *this;
  }
  constexpr bool operator==(const DerivativeNeeds&) const = default;
};

// Whether the signals are all selections with pairwise disjoint columns: a residual whose
// Jacobian comes from them alone may assign its blocks in place (its other columns keep the zeros
// of make_data) instead of zeroing R and accumulating chain()s.
[[nodiscard]] bool disjoint_selections(const SignalLayout& layout,
                                       std::initializer_list<Signal> signals);

class Signals {
 public:
  explicit Signals(const SignalLayout& layout);

  [[nodiscard]] const SignalLayout& layout() const { return layout_; }
  [[nodiscard]] bool has(Signal s) const { return layout_.has(s); }
  [[nodiscard]] int dim(Signal s) const { return layout_[s].dim; }

  [[nodiscard]] Eigen::VectorXd& value(Signal s) { return values_[index(s)]; }
  [[nodiscard]] const Eigen::VectorXd& value(Signal s) const { return values_[index(s)]; }
  // Dense signals only: d(signal)/dz, dim x nz.
  [[nodiscard]] Eigen::MatrixXd& jacobian(Signal s) {
    assert(layout_[s].structure == SignalStructure::dense);
    return jacobians_[index(s)];
  }
  [[nodiscard]] const Eigen::MatrixXd& jacobian(Signal s) const {
    assert(layout_[s].structure == SignalStructure::dense);
    return jacobians_[index(s)];
  }

  // dr_dz[:, cols of s] += dr_ds * d(signal)/dz, with dr_ds of size (nr x dim(s)).
  void chain(Signal s, const Eigen::Ref<const Eigen::MatrixXd>& dr_ds,
             Eigen::Ref<Eigen::MatrixXd> dr_dz) const;
  // dr_dz[:, cols of s] += scale * d(signal)/dz, for residuals r = scale * s + const.
  void chain_identity(Signal s, double scale, Eigen::Ref<Eigen::MatrixXd> dr_dz) const;
  // Nonzero columns of d(signal)/dz.
  [[nodiscard]] int col_begin(Signal s) const { return layout_[s].col_begin; }
  [[nodiscard]] int col_end(Signal s) const { return layout_[s].col_end; }

  // Robot kinematics at this node's (q, v), see the header comment. Set by the Dynamics.
  const multibody::Model* model = nullptr;
  multibody::Data* kinematics = nullptr;

  // The LOCAL_WORLD_ALIGNED Jacobian (6 x nv) of `frame` at this node's q, from the joint
  // Jacobians in `kinematics` (so in calc_diff, after the Dynamics' calc_diff), computed once and
  // shared by every reader of the node (the frame costs, a Dynamics at its contact frame): the
  // cache remembers the frame and the q signal it was formed at and is formed again when either
  // differs. Needs the q signal.
  [[nodiscard]] const multibody::Matrix6X& frame_jacobian_lwa(multibody::FrameId frame) const;

 private:
  static std::size_t index(Signal s) { return static_cast<std::size_t>(s); }

  SignalLayout layout_;
  std::array<Eigen::VectorXd, kSignalCount> values_;
  std::array<Eigen::MatrixXd, kSignalCount> jacobians_;
  // frame_jacobian_lwa's cache (one frame).
  mutable multibody::Matrix6X frame_J_;
  mutable Eigen::VectorXd frame_q_;
  mutable multibody::FrameId frame_id_{};
  mutable bool frame_valid_ = false;
};

}  // namespace ffmpc::ocp
