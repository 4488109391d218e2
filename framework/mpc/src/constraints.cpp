#include "ffmpc/mpc/constraints.hpp"

#include <limits>
#include <string>

#include "ffmpc/multibody/robot_setup.hpp"

namespace ffmpc::mpc {

namespace {

// [controller.constraints] (torque_limit: multibody::read_torque_limit's).
struct ConstraintKeys {
  bool torque = false, normal_force = false;
  double normal_force_min = 0.0, friction_cone = 0.0;
  static void declare(Declaration<ConstraintKeys>& d) {
    d.key("torque", &ConstraintKeys::torque)
        .doc("bound the joint torques (tau or w) by torque_limit");
    d.key("normal_force", &ConstraintKeys::normal_force)
        .doc("bound the normal force state from below by normal_force_min");
    d.key("normal_force_min", &ConstraintKeys::normal_force_min).unit("N").doc("that bound");
    d.key("friction_cone", &ConstraintKeys::friction_cone)
        .bounds(non_negative())
        .doc("μ of a friction cone on a 3D force state; 0: none");
  }
};

}  // namespace

KeyList constraint_keys() {
  KeyList out = keys<ConstraintKeys>();
  for (KeyInfo& k : keys<multibody::TorqueLimitKeys>()) out.push_back(std::move(k));
  return out;
}

Result<ocp::NodeConstraints> read_constraints(const ConfigView& controller,
                                              const Formulation& formulation) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  auto table = controller.optional_table("constraints");
  if (!table) return std::unexpected(table.error());
  ocp::NodeConstraints out;
  if (!*table) return out;
  const ConfigView& c = **table;
  const ocp::SignalLayout& layout = formulation.dynamics()->signal_layout();
  const multibody::Model& model = formulation.model();

  const ConstraintKeys keys = FFMPC_TRY(parse<ConstraintKeys>(c));
  auto limit = multibody::read_torque_limit(c, model);
  if (!limit) return std::unexpected(limit.error());
  if (keys.torque) {
    const Eigen::VectorXd& upper = *limit;
    for (const ocp::Signal s : {ocp::Signal::tau, ocp::Signal::w}) {
      if (layout.has(s) && layout[s].dim == upper.size()) out.bounds.push_back({s, -upper, upper});
    }
    if (out.bounds.empty()) {
      return std::unexpected(
          c.error("torque", "the '" + std::string(formulation.name()) +
                                "' formulation has no joint torque in its state or control"));
    }
  }

  if (keys.normal_force) {
    const ocp::SignalShape& s = layout[ocp::Signal::lambda];
    if (s.structure != ocp::SignalStructure::selection || s.dim == 0) {
      return std::unexpected(
          c.error("normal_force", "needs a formulation with the contact force in its state; '" +
                                      std::string(formulation.name()) + "' has none"));
    }
    ocp::SignalBound b{ocp::Signal::lambda, Eigen::VectorXd::Constant(s.dim, -inf),
                       Eigen::VectorXd::Constant(s.dim, inf)};
    for (int i = 0; i < s.dim; ++i) {
      if (layout.contact.axes[static_cast<std::size_t>(i)] == 2) b.lower[i] = keys.normal_force_min;
    }
    out.bounds.push_back(std::move(b));
  }

  if (keys.friction_cone > 0.0) out.friction_cone = ocp::FrictionCone{keys.friction_cone};

  if (Status ok = out.check(layout); !ok) {
    return std::unexpected(
        c.locate(std::move(ok.error()), out.friction_cone ? "friction_cone" : "torque"));
  }
  return out;
}

}  // namespace ffmpc::mpc
