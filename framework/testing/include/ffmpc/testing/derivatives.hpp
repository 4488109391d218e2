#pragma once
// Derivatives, checked: a piece's calc_diff against central differences of its calc, at given
// points, with the worst error of each block of derivatives (which derivative, which entry).
// For contact models, cost terms, dynamics and whole Actions, built-in or a plugin's alike; the
// tests, the examples and `ffmpc check --derivatives` use it.
//
//   const auto points = testing::random_points(dynamics, x0, u0, {inactive, active}, {});
//   const testing::DerivativeReport report = testing::check_dynamics(dynamics, points);
//   if (!report.passes(1e-6)) std::puts(report.to_string(1e-6).c_str());
//
// The error of a block is max |analytic - numeric| over its entries, relative to
// max(1, max |numeric|) over the block: absolute for small derivatives, relative for large ones.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/mpc/contact_model.hpp"
#include "ffmpc/ocp/action.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/ocp/dynamics.hpp"

namespace ffmpc::testing {

// The worst entry of one block of derivatives over the points checked.
struct BlockError {
  std::string block;  // e.g. "Fx", "d(lambda_rate)/dz", "cost 'force': dr/dz"
  double error = 0.0;
  Eigen::Index row = 0;
  Eigen::Index col = 0;
  double analytic = 0.0;
  double numeric = 0.0;
  int point = 0;  // index of the point where the worst entry is
};

class DerivativeReport {
 public:
  // Compares one block at one point; the report keeps the worst of each block name.
  void compare(std::string_view block, const Eigen::Ref<const Eigen::MatrixXd>& analytic,
               const Eigen::Ref<const Eigen::MatrixXd>& numeric, int point);
  // Adds the blocks of `other`, their names prefixed (e.g. "contact model 'linear': ").
  void append(const DerivativeReport& other, std::string_view prefix = {});

  [[nodiscard]] const std::vector<BlockError>& blocks() const { return blocks_; }
  [[nodiscard]] std::vector<BlockError> over(double tolerance) const;
  [[nodiscard]] bool passes(double tolerance) const { return over(tolerance).empty(); }
  // One line per block: "ok   Fx: 3.1e-10 at (4, 2)" or "FAIL ...: ... analytic a, numeric n".
  [[nodiscard]] std::string to_string(double tolerance) const;

 private:
  std::vector<BlockError> blocks_;
};

// f(x, out) writes f(x) into out (sized m by the caller's first call).
using VectorFunction =
    std::function<void(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& out)>;
// The m x n Jacobian of f at x by central differences, the step chosen per entry
// (ocp::central_difference_step).
[[nodiscard]] Eigen::MatrixXd central_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                               Eigen::Index m);

// A point of a node: (x, u) and the contact mode it is evaluated in.
struct NodePoint {
  Eigen::VectorXd x;
  Eigen::VectorXd u;
  ocp::ContactMode contact;
};

struct PointOptions {
  int count = 4;  // per contact mode
  std::uint64_t seed = 1;
  double spread = 0.05;  // x_i, u_i drawn in x0_i ± spread * max(1, |x0_i|)
};

// `options.count` points per contact mode, drawn uniformly around (x0, u0).
[[nodiscard]] std::vector<NodePoint> random_points(const Eigen::VectorXd& x0,
                                                   const Eigen::VectorXd& u0,
                                                   std::span<const ocp::ContactMode> modes,
                                                   const PointOptions& options);

// F_x, F_u and the Jacobian of every dense signal.
[[nodiscard]] DerivativeReport check_dynamics(const ocp::Dynamics& dynamics,
                                              std::span<const NodePoint> points);
// A cost term's R = dr/dz, on the signals `dynamics` computes at the points.
[[nodiscard]] DerivativeReport check_cost(const ocp::Cost& cost, const ocp::Dynamics& dynamics,
                                          std::span<const NodePoint> points);
// A whole node: F_x, F_u and the cost gradient L_z (a terminal node: L_x only; L_zz is the
// Gauss-Newton Hessian, not the cost's, and is not checked). Each point's contact mode is set
// on the action for its evaluation and restored after.
[[nodiscard]] DerivativeReport check_action(ocp::Action& action, std::span<const NodePoint> points);

// A point of a contact model.
struct ContactPoint {
  mpc::ContactKinematics kinematics;
  Eigen::VectorXd lambda;
};
// Kinematics with each component in ± (deflection, velocity, acceleration) scales around
// `center`, and λ in ± lambda_scale.
[[nodiscard]] std::vector<ContactPoint> random_contact_points(int dim,
                                                              const mpc::ContactKinematics& center,
                                                              const Eigen::Vector3d& scales,
                                                              double lambda_scale, int count,
                                                              std::uint64_t seed);
// ∂λ̇/∂Δp, ∂λ̇/∂ṗ, ∂λ̇/∂p̈ and ∂λ̇/∂λ.
[[nodiscard]] DerivativeReport check_contact_model(const mpc::ContactModel& model,
                                                   std::span<const ContactPoint> points);

}  // namespace ffmpc::testing
