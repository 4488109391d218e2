#pragma once
// Cost: one cost term on signals, the weighted quadratic c * 1/2 * sum_i (w_i r_i)^2 of a
// residual r (docs/architecture.md "One MPC node"), Gauss-Newton: its Hessian is
// c * R^T diag(w^2) R with R = dr/dz.
//
// How to implement one (a plugin's cost term is written the same way):
//   class MyCost final : public ocp::Cost {
//     MyCost() : Cost(nr, reference_size) {}
//     Status check(const SignalLayout&) const override;   // signals it needs are present
//     void calc(CostData&, const Signals&) const override;       // d.r
//     void calc_diff(CostData&, const Signals&) const override;  // optional (below): d.R
//                                     // (after calc), via Signals::chain / chain_identity; set
//                                     // d.col_begin/end (and, optionally, declare the identity
//                                     // block and the dense spans: d.clear_columns(),
//                                     // d.declare_identity, d.add_dense_columns)
//     std::unique_ptr<Cost> clone() const override;  // a copy, for another node
//     DerivativeNeeds derivative_needs() const override;  // optional: what calc_diff reads
//   };
// A term that implements only calc is differentiated numerically (the default calc_diff): central
// differences of calc over each entry of each signal it has (a q or v entry with the forward
// kinematics at the perturbed point), the step chosen per entry, chained through the signals'
// Jacobians; the log says so once, and its first calc_diff allocates the workspace.
// The weight c, the axes weights w, the on/off switch and the reference are per node: each node
// (Action) holds its own Cost objects, which the task changes between solves without
// allocating (set_weight, set_reference with a vector of the same size, set_active).
#include <array>
#include <cassert>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/signals.hpp"

namespace ffmpc::ocp {

// What a cost factory may use besides its [[cost]] table: the robot model, the formulation's
// signal layout, the end-effector frame ([robot] contact_frame) and the robot's q0.
struct CostContext {
  std::shared_ptr<const multibody::Model> model;
  SignalLayout layout;
  multibody::FrameId end_effector{};
  Eigen::VectorXd q0;
};

class Cost;

// For Cost::check(): an error naming the missing signal and `who` needs it.
[[nodiscard]] Status require_signal(const SignalLayout& layout, Signal s, std::string_view who);

// The workspace of a numerical calc_diff: signals and kinematics at the perturbed point.
struct NumericalCostWorkspace {
  NumericalCostWorkspace(const Signals& signals, int nr);
  Signals signals;
  std::unique_ptr<multibody::Data> kinematics;  // none when the signals have no robot model
  Eigen::VectorXd r;
  Eigen::VectorXd r_plus;
  Eigen::MatrixXd dr_ds;  // nr x the largest signal's dim
};

struct CostData {
  CostData(const Cost& cost, const SignalLayout& layout);
  virtual ~CostData() = default;
  CostData(const CostData&) = delete;
  CostData& operator=(const CostData&) = delete;

  Eigen::VectorXd r;  // residual, nr
  Eigen::MatrixXd R;  // dr/dz, nr x nz; zero outside [col_begin, col_end)
  int col_begin = 0;
  int col_end = 0;
  // Optional structure of R for the Action's Gauss-Newton accumulation, declared by calc_diff
  // (undeclared: [col_begin, col_end) is one dense block): clear_columns(), then optionally
  // declare_identity(c), that the columns [c, c + nr) of R are exactly the identity, and
  // add_dense_columns for the spans that hold R's other nonzero columns (disjoint from the
  // identity; none when R is a pure selection). The Action then adds the identity's blocks of
  // Rᵀ W R as a diagonal and a copy, and forms products over the dense spans only, skipping the
  // zero columns between them (e.g. the v columns of a term on q and λ).
  struct ColumnSpan {
    int begin = 0;
    int end = 0;
  };
  static constexpr int kMaxDenseSpans = 3;
  void clear_columns() {
    identity_col_ = -1;
    ndense_ = 0;
  }
  void declare_identity(int col) {
    assert(ndense_ >= 0 && "clear_columns first");
    identity_col_ = col;
  }
  // Adds [begin, end) to the dense spans (ascending, disjoint), merged with the spans it
  // overlaps or touches; an empty span adds nothing. At most kMaxDenseSpans disjoint spans.
  void add_dense_columns(int begin, int end);
  [[nodiscard]] bool columns_declared() const { return ndense_ >= 0; }
  // -1: no identity block.
  [[nodiscard]] int identity_col() const { return identity_col_; }
  [[nodiscard]] std::span<const ColumnSpan> dense_spans() const {
    return {dense_.data(), static_cast<std::size_t>(ndense_ < 0 ? 0 : ndense_)};
  }
  // Workspaces of the Action's Gauss-Newton accumulation.
  Eigen::VectorXd scaled_w2;   // c * w^2 (c with the node's dt)
  Eigen::VectorXd weighted_r;  // c * w^2 . r
  Eigen::MatrixXd weighted_R;  // c * diag(w^2) R on the dense columns, row k at k * nz (packed)
  std::unique_ptr<NumericalCostWorkspace>
      numdiff;  // the default calc_diff's, made by its first call

 private:
  int identity_col_ = -1;
  std::array<ColumnSpan, kMaxDenseSpans> dense_{};
  int ndense_ = -1;  // -1: undeclared
};

class Cost {
 public:
  // The plugin Registry's kind for cost terms and the factory type. A factory reads the
  // term-specific keys of its [[cost]] table (the node-level keys type, weight,
  // terminal_weight, axes_weights, node_gain are read by add_configured_cost).
  static constexpr std::string_view plugin_kind = "cost";
  static constexpr std::string_view config_table = "cost[]";
  using Factory =
      std::function<Result<std::unique_ptr<Cost>>(const ConfigView&, const CostContext&)>;

  // nr: residual size; reference_size: size of the reference vector (0 if it has none).
  Cost(int nr, int reference_size);
  virtual ~Cost() = default;

  [[nodiscard]] int nr() const { return nr_; }

  [[nodiscard]] double weight() const { return weight_; }
  void set_weight(double c) { weight_ = c; }
  [[nodiscard]] const Eigen::VectorXd& axes_weights() const { return axes_weights_; }
  void set_axes_weights(const Eigen::Ref<const Eigen::VectorXd>& w);
  [[nodiscard]] bool active() const { return active_; }
  void set_active(bool on) { active_ = on; }
  // The reference (its layout is documented by each term); set_reference keeps the size.
  [[nodiscard]] const Eigen::VectorXd& reference() const { return reference_; }
  void set_reference(const Eigen::Ref<const Eigen::VectorXd>& reference);

  // Whether the signals this term reads exist in a formulation's layout (a Problem refuses a
  // cost that fails it, with this message).
  [[nodiscard]] virtual Status check(const SignalLayout& layout) const = 0;
  [[nodiscard]] virtual std::unique_ptr<CostData> make_data(const SignalLayout& layout) const;
  virtual void calc(CostData& data, const Signals& signals) const = 0;
  // The default differentiates calc numerically (header comment) and leaves data.r as calc did.
  virtual void calc_diff(CostData& data, const Signals& signals) const;
  [[nodiscard]] virtual std::unique_ptr<Cost> clone() const = 0;
  // What calc_diff reads beyond calc's results (signals.hpp): the signals it chains through and
  // whether it reads the kinematics' joint Jacobians. The default, everything, is always right; a
  // term that declares less lets a terminal node skip the dynamics derivatives it does not need.
  [[nodiscard]] virtual DerivativeNeeds derivative_needs() const { return DerivativeNeeds::all(); }

  // c * 1/2 * sum (w_i r_i)^2 of the residual in data (after calc).
  [[nodiscard]] double value(const CostData& data) const;
  // How the numerical calc_diff's notice names the term: its type (a Python term its class).
  [[nodiscard]] virtual std::string differentiated_name() const;

 protected:
  Cost(const Cost&) = default;
  Cost& operator=(const Cost&) = default;

 private:
  int nr_;
  double weight_ = 1.0;
  Eigen::VectorXd axes_weights_;
  bool active_ = true;
  Eigen::VectorXd reference_;
  // Shared by a term and its copies (one per node), so that the notice is given once.
  std::shared_ptr<std::once_flag> numerical_notice_ = std::make_shared<std::once_flag>();
};

}  // namespace ffmpc::ocp
